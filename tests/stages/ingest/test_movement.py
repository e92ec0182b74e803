"""Movement-file parsing: every bad-input class is dropped or repaired and counted, never silently kept."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stages.ingest.movement import _fast, _header, _slow, parse_movement
from stages.ingest.parse import RejectedFile
from tests.stages.ingest.define_files import HEADER4, HEADER6, movement_rows

CLEAN = (HEADER4 + "\n" + "\n".join(movement_rows(10.0, (3.0, -4.0))) + "\n").encode()


def _body(*rows: str, header: str = HEADER4, end: str = "\n") -> bytes:
    return (header + "\n" + "\n".join(rows) + end).encode()


def test_clean_4col_file_keeps_every_row() -> None:
    m = parse_movement(CLEAN)
    assert m.source_format == "define-4col"
    assert m.source_rows == 40 and len(m.t_raw) == 40
    assert m.dropped == {} and m.repaired_counts == {}
    assert m.t_raw[0] == 10.0 and m.x[0] == -4.5 and m.z[0] == -4.5
    assert m.texts[0] == ("10.000", "-4.5", "-4.5", "86.1859")


def test_6col_release_header_keeps_text_columns() -> None:
    m = parse_movement(
        (HEADER6 + "\n" + "\n".join(movement_rows(1.0, (3.0, -4.0), six=True)) + "\n").encode()
    )
    assert m.source_format == "define-6col"
    assert m.columns[-2:] == ("Sound On", "Lights On")
    assert m.texts[0][-2:] == ("True", "False")


def test_crlf_and_bom_are_read_like_lf() -> None:
    crlf = b"\xef\xbb\xbf" + CLEAN.replace(b"\n", b"\r\n")
    a, b = parse_movement(crlf), parse_movement(CLEAN)
    assert np.array_equal(a.t_raw, b.t_raw) and a.texts == b.texts and a.dropped == {}


@pytest.mark.parametrize(
    ("bad_row", "reason"),
    [
        ("1.5,\x00\xff,2,3", "unparsable"),
        ("1.5,abc,2,3", "unparsable"),
        ("1.5,1_0,2,3", "unparsable"),
        ("1.5,nan,2,3", "non_finite"),
        ("1.5,1,inf,3", "non_finite"),
        ("1.5,5000,2,3", "out_of_range"),
        ("1.5,1,2", "wrong_field_count"),
        ("1.5,1,2,3,4", "wrong_field_count"),
        ("", "blank"),
        ("0.5,1,2,3", "out_of_order"),
        ("1.0,1,2,3", "duplicate_time"),
    ],
)
def test_bad_rows_are_dropped_and_counted(bad_row: str, reason: str) -> None:
    data = _body("1.0,0,0,10", bad_row, "2.0,0.1,0,10", "3.0,0.2,0,10").replace(b"\x00\xc3\xbf", b"\x00\xff")
    m = parse_movement(data)
    assert m.dropped == {reason: 1}
    assert m.source_rows == 4 and len(m.t_raw) == 3
    assert list(m.row_index) == [0, 2, 3]


def test_binary_junk_bytes_do_not_survive() -> None:
    m = parse_movement(_body("1.0,0,0,10").rstrip(b"\n") + b"\n\xde\xad\xbe\xef,\x01\x02,3,4\n2.0,1,1,10\n")
    assert m.dropped == {"unparsable": 1}
    assert all("\ufffd" not in text for row in m.texts for text in row)


def test_truncated_last_line_is_counted_as_truncated() -> None:
    m = parse_movement(_body("1.0,0,0,10", "2.0,1,1,10", "3.0,1.", end=""))
    assert m.dropped == {"truncated": 1} and len(m.t_raw) == 2


def test_whitespace_and_rot_y_wrap_are_repaired() -> None:
    m = parse_movement(_body("1.0, 0 ,0,10", "2.0,1,1,-90", "3.0,1,2,10"))
    assert m.repaired_counts == {"rot_y_wrapped": 1, "whitespace_trimmed": 1}
    assert m.repaired[0] == ("whitespace_trimmed",) and m.repaired[1] == ("rot_y_wrapped",)
    assert m.rot_y[1] == 270.0 and m.texts[0][1] == "0"


@pytest.mark.parametrize(
    ("data", "reason"),
    [
        (b"", "empty movement file"),
        (b"\xef\xbb\xbf\r\n", "empty movement file"),
        (HEADER4.encode() + b"\n", "fewer than 2 usable rows"),
        (b"x,y\n1,2\n", "header is not DeFINE's"),
        (_body("1.0,nan,0,1", "2.0,nan,0,1"), "fewer than 2 usable rows"),
    ],
)
def test_unusable_files_are_rejected_with_a_reason(data: bytes, reason: str) -> None:
    with pytest.raises(RejectedFile, match=reason):
        parse_movement(data)


def test_fast_and_slow_paths_agree_on_clean_files() -> None:
    columns, body, terminated = _header(CLEAN)
    fast, slow = _fast(columns, body), _slow(columns, body, terminated)
    assert fast is not None
    for name in ("t_raw", "x", "z", "rot_y", "row_index"):
        assert np.array_equal(getattr(fast, name), getattr(slow, name))
    assert (fast.texts, fast.repaired, fast.dropped) == (slow.texts, slow.repaired, slow.dropped)


@settings(max_examples=150, deadline=None)
@given(
    cut=st.integers(min_value=0, max_value=len(CLEAN)),
    junk=st.binary(max_size=30),
    where=st.integers(min_value=0, max_value=len(CLEAN)),
)
def test_mutated_files_never_raise_anything_else_and_rows_add_up(cut: int, junk: bytes, where: int) -> None:
    data = (CLEAN[:where] + junk + CLEAN[where:])[: max(cut, 1)]
    try:
        m = parse_movement(data)
    except RejectedFile:
        return
    assert len(m.t_raw) + sum(m.dropped.values()) == m.source_rows
    assert np.all(np.diff(m.t_raw) > 0) and np.all(np.isfinite(m.x))
