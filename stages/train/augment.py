"""Room-symmetry copies of demonstrations: the training data's augmentation (``--no-augment`` turns it off).

A person's reading of the fly does not depend on which way the room faces: reflected or turned with the
room, a trial is as plausible a trial as the one recorded. Every training episode therefore also appears in
each symmetry of its room that maps the grid onto itself: the 4 reflections of a rectangular room (identity,
x, y, both) and, in a square room, the 4 more that swap the axes (the dihedral group of the square). A copy
moves the path, the cells, the moves, every fly sample, the stimulus, the goal and the strategy point by the
same matrix about the room's centre; times, in-view flags and everything else stay. Each epoch draws one
copy per episode (``stages.train.fit``), so an epoch costs what it did and the model sees a room from
another side each time. This is what keeps a network from learning where goals were in the training
layouts (a position relative to the fly's sightings that holds only in one orientation) instead of how to
read the fly; the relative kinds (``sightings``, ``circle``) are symmetric in the room's orientation by
construction, the kinds with absolute position (``position``, ``full``) are not, and train unaugmented.
Validation and test episodes are never copied.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from stages.common.nav.belief import StimulusTrack
from stages.common.nav.mdp import MOVES, Grid
from stages.train.demos import Demo

__all__ = ["room_symmetries", "symmetric_copies", "transformed"]

_MOVE_INDEX = {m: i for i, m in enumerate(MOVES)}


def room_symmetries(room_size_xy: tuple[float, float]) -> list[np.ndarray]:
    """The ``(2, 2)`` integer matrices that map a room of this size onto itself, the identity first."""
    out = [np.diag([sx, sy]).astype(np.int64) for sx in (1, -1) for sy in (1, -1)]
    w, h = room_size_xy
    if abs(w - h) <= 1e-9 * max(w, h):
        out += [np.array([[0, sx], [sy, 0]], dtype=np.int64) for sx in (1, -1) for sy in (1, -1)]
    return out


def _points(xy: Any, a: np.ndarray) -> Any:
    return None if xy is None else np.asarray(xy, dtype=np.float64) @ a.T


def _info(info: dict[str, Any], a: np.ndarray) -> dict[str, Any]:
    out = dict(info)
    for key in ("goals", "strategy_point"):
        if info.get(key) is not None:
            out[key] = _points(info[key], a).tolist()
    return out


def transformed(demo: Demo, a: np.ndarray, grid: Grid) -> Demo:
    """``demo`` moved by the room symmetry ``a`` (module doc); ``grid``: the room's grid."""
    nx, ny = grid.nx, grid.ny
    iy, ix = np.divmod(demo.states, nx)
    centred = np.stack([ix - (nx - 1) / 2, iy - (ny - 1) / 2], axis=-1) @ a.T
    jx = np.rint(centred[:, 0] + (nx - 1) / 2).astype(np.int64)
    jy = np.rint(centred[:, 1] + (ny - 1) / 2).astype(np.int64)
    moves = np.array([_MOVE_INDEX[(int(dx), int(dy))] for dx, dy in np.array(MOVES) @ a.T], dtype=np.int64)
    seen = demo.sightings
    stim = demo.stimulus
    return dataclasses.replace(
        demo,
        states=jy * nx + jx,
        moves=moves[demo.moves],
        stimulus=StimulusTrack(stim.t, _points(stim.xy, a)) if stim is not None else None,
        track_xy=_points(demo.track_xy, a),
        goal_xy=_points(demo.goal_xy, a),
        info=_info(demo.info, a),
        sightings=dataclasses.replace(seen, xy=_points(seen.xy, a)) if seen is not None else None,
    )


def symmetric_copies(demos: Sequence[Demo], grid: Grid) -> tuple[list[Demo], int]:
    """Every demo in every symmetry of its room, episode-major (copy ``j`` of demo ``i`` at ``i * V + j``,
    ``j = 0`` the demo itself), and ``V``; ``grid``: the shared grid shape (each demo's own room size)."""
    if not demos:
        return [], 1
    sizes = {(d.grid or grid).room_size_xy for d in demos}
    counts = {len(room_symmetries(s)) for s in sizes}
    copies = min(counts)  # rooms of one grid shape share their aspect ratio, so one count
    out = []
    for d in demos:
        g = d.grid or grid
        out += [
            d if j == 0 else transformed(d, a, g)
            for j, a in enumerate(room_symmetries(g.room_size_xy)[:copies])
        ]
    return out, copies
