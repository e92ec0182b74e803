"""DeFINE's MiniJSON reader and writer on DeFINE's own settings files."""

from __future__ import annotations

from pathlib import Path

import pytest

from stages.common.define.format import format_single, minijson, parse_minijson

SAMPLE = Path(__file__).resolve().parents[4].parent / "shared" / "define-sample"


def test_bad_number_reads_as_zero_like_minijson() -> None:
    text = '{\n\t"keyword" : "none",\n\t"distance_deadzone": 0.3f\n}'
    assert parse_minijson(text) == {"keyword": "none", "distance_deadzone": 0}
    assert parse_minijson('{"a": [1, 2.5f, "0.3f"]}') == {"a": [1, 0, "0.3f"]}


def test_not_json_is_an_error() -> None:
    with pytest.raises(ValueError):
        parse_minijson('{"a": }')


def test_session_copies_of_the_sample_round_trip() -> None:
    session = SAMPLE / "scenario1_keyboard" / "P_190607133219" / "S001"
    if not session.is_dir():
        pytest.skip("../shared/define-sample not present")
    names = ("environmentSettings.json", "locomotionSettings.json", "scenarioSettings.json", "notes.json")
    for name in names:
        text = (session / name).read_text()
        assert minijson(parse_minijson(text)) == text


def test_time_has_at_most_four_decimals_once_rounded() -> None:
    assert format_single(round(5.123456789, 4)) == "5.1235"
    assert format_single(round(1767.1094, 4)) == "1767.109"
