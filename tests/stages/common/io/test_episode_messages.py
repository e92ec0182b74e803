"""The batch encoders write exactly the bytes of their one-row forms (and of ``json.dumps``)."""

from __future__ import annotations

import json

from hypothesis import given, settings
from hypothesis import strategies as st

from stages.common.io.episode_messages import (
    ROOM_FRAME,
    encode_raw_row,
    encode_raw_rows,
    format_rows,
    pose_template,
)

_FLOATS = st.floats(allow_nan=False, allow_infinity=False, width=64)
_ROW = st.tuples(
    st.integers(0, 2**40), st.integers(0, 10**9 - 1), _FLOATS, _FLOATS, _FLOATS, _FLOATS, _FLOATS
)


@settings(max_examples=80, deadline=None)
@given(rows=st.lists(_ROW, max_size=40))
def test_format_rows_is_row_by_row_formatting(
    rows: list[tuple[int, int, float, float, float, float, float]],
) -> None:
    template = pose_template(ROOM_FRAME)
    batch = format_rows(template, iter(rows), len(rows))
    assert batch == [(template % row).encode() for row in rows]
    for blob, (sec, nsec, x, y, z, qz, qw) in zip(batch, rows, strict=True):
        message = json.loads(blob)
        assert message["timestamp"] == {"sec": sec, "nsec": nsec}
        assert message["pose"]["position"] == {"x": x, "y": y, "z": z}
        assert (message["pose"]["orientation"]["z"], message["pose"]["orientation"]["w"]) == (qz, qw)


_TEXT = st.text(alphabet="abcXYZ019_.+- ", max_size=8)


@settings(max_examples=60, deadline=None)
@given(
    rows=st.lists(st.tuples(_TEXT, _TEXT, _TEXT), max_size=20),
    fixes=st.lists(st.sampled_from([(), ("whitespace_trimmed",), ("rot_y_wrapped", "whitespace_trimmed")])),
)
def test_raw_rows_batch_equals_one_by_one(
    rows: list[tuple[str, str, str]], fixes: list[tuple[str, ...]]
) -> None:
    columns = ("time", "pos_x", "Lights On")
    repaired = [fixes[i % len(fixes)] if fixes else () for i in range(len(rows))]
    ns = [i * 1_000_500_000 for i in range(len(rows))]
    index = list(range(3, 3 + len(rows)))
    batch = encode_raw_rows(ns, index, columns, rows, repaired)
    single = [
        encode_raw_row(n, r, dict(zip(columns, row, strict=True)), fix)
        for n, r, row, fix in zip(ns, index, rows, repaired, strict=True)
    ]
    assert batch == single
