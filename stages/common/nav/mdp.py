"""The navigation MDP shared by training and planning (numpy only): grid, actions, features.

States are the cells of a grid laid over the room (frame ``room``, origin at the room centre, cell size
``cell_size_m``; training and the robot use 20 cells along the room's longer side, :meth:`Grid.for_room`,
so every square room, 6 or 12 m, is the paper's 20 x 20 = 400 states). Actions are the
8 moves to a neighbouring cell plus ``exit``, which leads to an absorbing zero-reward end state: an episode
is a sequence of moves ended by one exit. Moves through a wall (off the grid) are not available. Standing
still is not an MDP action: demonstrations are collapsed to cell changes and the time spent in a cell is
modelled apart (a per-step stay probability, see ``stages.train.demos``).

State index ``s = iy * nx + ix``; cell ``(ix, iy)`` has centre
``(-w/2 + (ix + 0.5) * cell, -h/2 + (iy + 0.5) * cell)``.

The reward's inputs (the cell relative to the observer's cue at each step, the walls, or the paper's
absolute position) are ``stages.common.nav.reward_features``; this module keeps the feature kinds' names and
the length scale ``FEATURE_SCALE_M`` they share. docs/TRAINING.md has the measurements behind the default.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from schemas.errors import ConfigError

__all__ = [
    "ACTION_NAMES",
    "DEFAULT_FEATURES",
    "EXIT",
    "FEATURE_KINDS",
    "FEATURE_SCALE_M",
    "MOVES",
    "MOVE_TYPE",
    "N_ACTIONS",
    "N_MOVES",
    "Grid",
    "canonical_kind",
]

#: (dx, dy) in cells of the 8 moves, counter-clockwise from +x.
MOVES: tuple[tuple[int, int], ...] = ((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1))
N_MOVES = len(MOVES)
EXIT = N_MOVES
N_ACTIONS = N_MOVES + 1
ACTION_NAMES: tuple[str, ...] = ("E", "NE", "N", "NW", "W", "SW", "S", "SE", "exit")
#: Move type of each move: 0 = straight, 1 = diagonal (each type has its own learned cost).
MOVE_TYPE = np.array([abs(dx) + abs(dy) - 1 for dx, dy in MOVES], dtype=np.int64)
FEATURE_SCALE_M = 5.0
#: ``sightings`` (the default): the learned reward reads the in-view sightings themselves
#: (``stages.common.nav.reward``); ``circle``: the Kasa circle-fit cue (the ablation row;
#: ``relative`` is its former name); ``full``: circle + absolute position; ``position``: the paper's.
#: ``default`` is an alias of the default kind.
FEATURE_KINDS = ("default", "sightings", "circle", "relative", "full", "position")
DEFAULT_FEATURES = "sightings"
_ALIASES = {"default": DEFAULT_FEATURES, "relative": "circle"}


@dataclass(frozen=True)
class Grid:
    """A ``nx`` x ``ny`` grid of square ``cell_size_m`` cells centred on the room's origin."""

    room_size_xy: tuple[float, float]
    cell_size_m: float = 0.5

    def __post_init__(self) -> None:
        w, h = self.room_size_xy
        if not (w > 0 and h > 0 and self.cell_size_m > 0):
            msg = f"grid: room size {self.room_size_xy} and cell size {self.cell_size_m} must be positive"
            raise ConfigError(msg)
        if min(w, h) / self.cell_size_m < 2:
            msg = (
                f"grid: room {self.room_size_xy} m is under two {self.cell_size_m} m cells; use smaller cells"
            )
            raise ConfigError(msg)

    @property
    def nx(self) -> int:
        return max(1, round(self.room_size_xy[0] / self.cell_size_m))

    @property
    def ny(self) -> int:
        return max(1, round(self.room_size_xy[1] / self.cell_size_m))

    @property
    def n_states(self) -> int:
        return self.nx * self.ny

    def cell_xy(self, xy: np.ndarray) -> np.ndarray:
        """Integer cell coordinates ``(..., 2)`` of points ``(..., 2)``; points outside are clipped in."""
        w, h = self.room_size_xy
        pts = np.asarray(xy, dtype=np.float64)
        ix = np.floor((pts[..., 0] + w / 2) / (w / self.nx)).astype(np.int64)
        iy = np.floor((pts[..., 1] + h / 2) / (h / self.ny)).astype(np.int64)
        return np.stack([np.clip(ix, 0, self.nx - 1), np.clip(iy, 0, self.ny - 1)], axis=-1)

    def state_of(self, xy: np.ndarray) -> np.ndarray:
        """State index of points ``(..., 2)``."""
        cell = self.cell_xy(xy)
        return cell[..., 1] * self.nx + cell[..., 0]

    def centres(self) -> np.ndarray:
        """Cell centres ``(S, 2)`` in metres, indexed by state."""
        w, h = self.room_size_xy
        xs = -w / 2 + (np.arange(self.nx) + 0.5) * (w / self.nx)
        ys = -h / 2 + (np.arange(self.ny) + 0.5) * (h / self.ny)
        gx, gy = np.meshgrid(xs, ys)
        return np.stack([gx.ravel(), gy.ravel()], axis=-1)

    def next_states(self) -> np.ndarray:
        """``(S, 8)`` successor of each state under each move, ``-1`` where a wall blocks it."""
        iy, ix = np.divmod(np.arange(self.n_states), self.nx)
        out = np.full((self.n_states, N_MOVES), -1, dtype=np.int64)
        for a, (dx, dy) in enumerate(MOVES):
            jx, jy = ix + dx, iy + dy
            ok = (jx >= 0) & (jx < self.nx) & (jy >= 0) & (jy < self.ny)
            out[ok, a] = jy[ok] * self.nx + jx[ok]
        return out

    def prev_states(self) -> np.ndarray:
        """``(S, 8)`` the state from which move ``a`` leads into each state, ``-1`` where none does."""
        nxt = self.next_states()
        out = np.full_like(nxt, -1)
        for a in range(N_MOVES):
            src = np.flatnonzero(nxt[:, a] >= 0)
            out[nxt[src, a], a] = src
        return out

    def chebyshev(self, a: np.ndarray | int, b: np.ndarray | int) -> np.ndarray:
        """Cell distance ``max(|dix|, |diy|)`` between states ``a`` and ``b`` (broadcasting)."""
        ay, ax = np.divmod(np.asarray(a), self.nx)
        by, bx = np.divmod(np.asarray(b), self.nx)
        return np.maximum(np.abs(ax - bx), np.abs(ay - by))

    @classmethod
    def for_room(cls, room_size_xy: tuple[float, float], cells: int = 20) -> Grid:
        """The grid of a room with ``cells`` square cells along its longer side."""
        w, h = float(room_size_xy[0]), float(room_size_xy[1])
        return cls((w, h), max(w, h) / cells)

    def spec(self) -> dict[str, float | int]:
        return {"cell_size_m": self.cell_size_m, "nx": self.nx, "ny": self.ny}


def canonical_kind(kind: str) -> str:
    """``kind`` with the aliases ``default`` and ``relative`` resolved; unknown kinds are refused."""
    if kind not in FEATURE_KINDS:
        msg = f"features: unknown kind {kind!r}; use one of {', '.join(FEATURE_KINDS)}"
        raise ConfigError(msg)
    return _ALIASES.get(kind, kind)
