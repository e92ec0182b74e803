"""The personal-data scan's gates only skip work: the findings equal running every pattern everywhere."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from miracle_reader.episode import exact_poses

from stages.verify.scan import PATTERNS, scan_exact_poses, scan_text_for_personal_data

#: digits, the separators the patterns use, letters, JSON punctuation, a non-ASCII digit and letter
_ALPHABET = "0123456789" * 3 + "-/._: " + "P_@\\abcxyzhome" + '{}",' + "\u0663\u00e9"


def _everywhere(text: str) -> list[str]:
    return [
        f"{kind} at offset {m.start()}" for kind, _gate, pattern in PATTERNS for m in pattern.finditer(text)
    ]


@settings(max_examples=400, deadline=None)
@given(st.text(alphabet=_ALPHABET, max_size=80))
def test_gated_scan_equals_the_ungated_scan(text: str) -> None:
    assert scan_text_for_personal_data(text) == _everywhere(text)


@pytest.mark.parametrize(
    "text",
    [
        "2023-01-05",
        "5.1.2023",
        "05/12/2023",
        "230105142233",
        "19990105",
        "at 9:05",
        "on 2023_12_31 and 31-12-1999",
        "20\u0662\u0663-01-05",  # Arabic-Indic digits: \\d matches them, the regex gate is used
        '{"sec":20230105,"nsec":1}',
    ],
)
def test_known_matches_are_still_found(text: str) -> None:
    found = scan_text_for_personal_data(text)
    assert found and found == _everywhere(text)


_INT = st.from_regex(r"0|[1-9][0-9]{0,13}", fullmatch=True)
_NUM = st.from_regex(r"-?(0|[1-9][0-9]{0,13})(\.[0-9]{1,14})?([eE][-+]?[0-9]{1,13})?", fullmatch=True)
_POSE = (
    '{{"timestamp":{{"sec":{},"nsec":{}}},"frame_id":"room","pose":{{"position":{{"x":{},"y":{},"z":{}}},'
    '"orientation":{{"x":0.0,"y":0.0,"z":{},"w":{}}}}}}}'
)


@settings(max_examples=400, deadline=None)
@given(st.lists(st.tuples(_INT, _INT, _NUM, _NUM, _NUM, _NUM, _NUM), min_size=1, max_size=4))
def test_exact_pose_scan_equals_the_ungated_scan(rows: list[tuple[str, ...]]) -> None:
    """Lines in the writer's exact pose form can only hold compact dates (scan_exact_poses' proof)."""
    text = "\n".join(_POSE.format(*row) for row in rows)
    assert exact_poses([(0, line.encode()) for line in text.split("\n")]) is not None
    assert scan_exact_poses(text.encode()) == scan_text_for_personal_data(text) == _everywhere(text)


def test_exact_pose_scan_finds_compact_dates() -> None:
    text = _POSE.format(1, 20230105, "-201201011200.5", "1e-20230105", "0.5", "0.0", "1.0")
    assert scan_exact_poses(text.encode()) == _everywhere(text) != []
