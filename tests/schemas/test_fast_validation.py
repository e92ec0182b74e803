"""The compiled validator that ``schemas.validate`` asks first is never more lenient than ``jsonschema``:
whatever it accepts, ``jsonschema`` accepts (mutations of a valid episode record, pose and raw row)."""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import schemas
from schemas import _fast_accepts
from schemas.errors import SchemaError
from tests.stages.common.io.test_episode_io import _meta

_JSON = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(2**70), 2**70)
    | st.floats(allow_nan=False)
    | st.text(max_size=20)
    | st.sampled_from(["p-0123456789ab", "p-0123456789ab\n", "training", "test", "scenario1", "1-9"]),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=8,
)
POSE = {
    "timestamp": {"sec": 1, "nsec": 5},
    "frame_id": "room",
    "pose": {
        "position": {"x": 1.0, "y": 2.0, "z": 0.0},
        "orientation": {"x": 0.0, "y": 0.0, "z": 0.1, "w": 1.0},
    },
}
RECORDS: dict[str, dict[str, Any]] = {"miracle.episode": _meta(), "foxglove.PoseInFrame": POSE}


def _mutate(record: dict[str, Any], path: list[str], value: Any) -> dict[str, Any]:
    out = dict(record)
    key = path[0] if path[0] in out else sorted(out)[sum(map(ord, path[0])) % len(out)]
    if len(path) > 1 and isinstance(out[key], dict) and out[key]:
        out[key] = _mutate(out[key], path[1:], value)
    else:
        out[key] = value
    return out


@settings(max_examples=400, deadline=None)
@given(
    name=st.sampled_from(sorted(RECORDS)),
    path=st.lists(st.text(max_size=12), min_size=1, max_size=3),
    value=_JSON,
    drop=st.booleans(),
)
def test_never_more_lenient(name: str, path: list[str], value: Any, drop: bool) -> None:
    record = _mutate(RECORDS[name], path, value)
    if drop:
        record.pop(sorted(record)[len(path) % len(record)])
    if _fast_accepts(name, record):
        assert schemas.validator(name).is_valid(record), record


def test_valid_records_pass_and_errors_keep_their_wording() -> None:
    for name, record in RECORDS.items():
        assert _fast_accepts(name, record)
        schemas.validate(name, record, "here")
    with pytest.raises(SchemaError, match=r"^here: does not match schema 'miracle.episode' at session: "):
        schemas.validate("miracle.episode", {**_meta(), "session": "one"}, "here")
