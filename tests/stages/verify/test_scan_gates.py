"""The personal-data scan's gates only skip work: the findings equal running every pattern everywhere."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stages.verify.scan import PATTERNS, scan_text_for_personal_data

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
