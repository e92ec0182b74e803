"""Every ``pattern`` the project checks means the whole string, in both validators ``schemas.validate`` uses.

``jsonschema`` applies a pattern with Python's ``re.search``, where ``$`` also matches before a final line
break (so ``"abc\\n"`` passed ``^[A-Za-z0-9]+$``); ``jsonschema_rs`` follows ECMA-262, where it does not.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import jsonschema
import jsonschema_rs
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import schemas
from schemas import WHOLE_STRING_END
from stages.handoff.config import HandoffConfig
from stages.handoff.errors import HandoffConfigError

_TEXT = st.characters(codec="ascii", exclude_characters="\r\n")


def _patterns(node: Any, where: str) -> Iterator[tuple[str, str]]:
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "pattern" and isinstance(value, str):
                yield where, value
            elif key == "patternProperties" and isinstance(value, dict):
                yield from ((f"{where}/patternProperties", k) for k in value)
            yield from _patterns(value, f"{where}/{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _patterns(value, f"{where}/{i}")


PATTERNS = sorted(
    {
        (f"{name}{where}", pattern)
        for name in schemas.available()
        for where, pattern in _patterns(schemas.load_schema(name), "")
    }
)


def test_the_schemas_have_patterns() -> None:
    assert len(PATTERNS) >= 20
    assert any("collect_session" in where for where, _p in PATTERNS)


@pytest.mark.parametrize(("where", "pattern"), PATTERNS, ids=[w for w, _p in PATTERNS])
def test_a_pattern_is_anchored_at_both_ends(where: str, pattern: str) -> None:
    assert pattern.startswith("^") and pattern.endswith(WHOLE_STRING_END), where
    depth = 0
    escaped = False
    for ch in pattern:  # a top-level | would anchor only one side: ^a|b$
        if escaped:
            escaped = False
        elif ch == "\\":
            escaped = True
        elif ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        else:
            assert not (ch == "|" and depth == 0), where


def _both(pattern: str, text: str) -> tuple[bool, bool]:
    schema = {"type": "string", "pattern": pattern}
    return (
        bool(jsonschema_rs.validator_for(schema).is_valid(text)),
        jsonschema.Draft202012Validator(schema).is_valid(text),
    )


@pytest.mark.parametrize(("where", "pattern"), PATTERNS, ids=[w for w, _p in PATTERNS])
@settings(max_examples=20, deadline=None)
@given(data=st.data())
def test_a_line_break_before_or_after_a_valid_value_is_refused_by_both(
    where: str, pattern: str, data: st.DataObject
) -> None:
    base = pattern.removesuffix(WHOLE_STRING_END.removeprefix("$"))
    value = data.draw(st.from_regex(base, fullmatch=True, alphabet=_TEXT))
    assert _both(pattern, value) == (True, True), (where, value)
    for bad in (value + "\n", "\n" + value, value + "\r\n", value + "\n\n"):
        assert _both(pattern, bad) == (False, False), (where, bad)


def test_validate_refuses_a_ppid_with_a_final_line_break() -> None:
    body = {
        "consent": True,
        "ppid": "abc\n",
        "details": {"age": 30, "gender": "", "degree": "", "background": ""},
        "app_time": 1.0,
    }
    with pytest.raises(schemas.SchemaError, match="at ppid"):
        schemas.validate("miracle.collect_session", body, "body")
    schemas.validate("miracle.collect_session", {**body, "ppid": "abc"}, "body")


def test_a_dataset_version_with_a_final_line_break_is_refused(tmp_path: Path) -> None:
    """The same loophole in a Python check: ``SEMVER.match`` accepted ``"1.0.0\\n"`` (``$``)."""
    with pytest.raises(HandoffConfigError, match=r"MAJOR\.MINOR\.PATCH"):
        HandoffConfig(dataset=tmp_path / "ds", out=tmp_path / "bundle", dataset_version="1.0.0\n")
    HandoffConfig(dataset=tmp_path / "ds", out=tmp_path / "bundle", dataset_version="1.0.0")
