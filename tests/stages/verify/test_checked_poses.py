"""The one-pass pose check shared by the schema check and the reader's decoder never passes a message the
schema or the log time refuses (``stages.common.io.bulk_check.checked_poses``)."""

from __future__ import annotations

import numpy as np

from stages.common.io.bulk_check import checked_poses


def _pose(sec: int, nsec: int, frame: str = "room", qx: str = "0.0", x: str = "1.5") -> bytes:
    return (
        f'{{"timestamp":{{"sec":{sec},"nsec":{nsec}}},"frame_id":"{frame}","pose":{{"position":'
        f'{{"x":{x},"y":-2.25,"z":0.0}},"orientation":{{"x":{qx},"y":0.0,"z":0.5,"w":0.75}}}}}}'
    ).encode()


def test_exact_poses_decoded_once() -> None:
    messages = [(0, _pose(0, 0)), (1_500_000_000, _pose(1, 500_000_000))]
    arrays = checked_poses(messages)
    assert arrays is not None
    stamps, values = arrays
    assert stamps.tolist() == [[0, 0], [1, 500_000_000]]
    assert np.array_equal(values, [[1.5, -2.25, 0.0, 0.5, 0.75]] * 2)


def test_refused_forms_are_left_to_the_full_check() -> None:
    good = (0, _pose(0, 0))
    assert checked_poses([good, (2, _pose(0, 1))]) is None  # timestamp differs from the log time
    assert checked_poses([good, (1_000_000_000, _pose(0, 1_000_000_000))]) is None  # nsec above the max
    assert checked_poses([good, (10, _pose(0, 10, frame="world"))]) is None  # not the writer's form
    assert checked_poses([good, (10, _pose(0, 10, qx="0.1"))]) is None
    assert checked_poses([good, (10, _pose(0, 10, x='"1"'))]) is None  # a string where a number goes
    assert checked_poses([good, (10, _pose(0, 10) + b"\n" + _pose(0, 10))]) is None  # two in one
    assert checked_poses([good, (10, _pose(2**62, 10))]) is None  # sec * 1e9 outside int64
    assert checked_poses([]) is None
