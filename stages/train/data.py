"""Demonstrations as tensors: the cue of every step as lattice indices, per-cell inputs, demonstrated steps.

The cue networks are evaluated once per batch on the whole lattice of cue inputs
(``stages.common.nav.reward_features.lattice_inputs``) and gathered per (episode, step, cell): the index of
cell ``s`` at step ``t`` is ``cue_base[n, t] + cell_base[s]`` (the lattice index splits into a part of the
snapped cue and a part of the cell). Steps are model steps (moves), at the wall times of the stay model.

Rooms of different sizes: every episode's grid has the same shape (``stages.train.loading``), the lattice
is kept per room (``lattice (R, L, 4)``: the same cell offsets in each room's metres) and a plan key is
``room * L + lattice base``. Move costs are learned per metre: a plan's cost per move is the cost per
metre times the move's length in its room (``stages.train.model.costs_for``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from stages.common.nav.belief import CueTrack
from stages.common.nav.mdp import EXIT, MOVE_TYPE, Grid
from stages.common.nav.reward_features import (
    CueState,
    FeatureSpec,
    cell_inputs,
    cue_state,
    episode_cue,
    lattice_index,
    lattice_inputs,
)
from stages.train.demos import Demo
from stages.train.errors import DemoError
from stages.train.softvi import Visitations

__all__ = [
    "DemoTensors",
    "demo_cue",
    "demo_fields",
    "demo_steps",
    "encode",
    "rooms_of",
    "seconds_per_step",
    "stay_probability",
]


@dataclass(frozen=True)
class DemoTensors:
    """``N`` episodes on one grid with ``horizon`` steps each (see the module doc)."""

    grid: Grid
    spec: FeatureSpec
    horizon: int
    lattice: torch.Tensor  # (R, L, 4) float32 cue inputs per room
    cue_base: torch.Tensor  # (N, H) int64: room * L + lattice base
    cell_base: torch.Tensor  # (S,) int64
    cells: dict[str, torch.Tensor]  # network -> (R, S, F) float32 per-cell inputs per room
    start: torch.Tensor  # (N,)
    steps: torch.Tensor  # (N, H) demonstrated state at each step, -1 after the exit
    acts: torch.Tensor  # (N, H) demonstrated action at each step (a move or EXIT), -1 after the exit
    last: torch.Tensor  # (N,) step of the exit (clipped to H - 1)
    moves: torch.Tensor  # (N, 2) demonstrated moves per type
    n_actions: torch.Tensor  # moves + the exit, per episode
    room_of: torch.Tensor  # (N,) room of each episode
    cell_m: torch.Tensor  # (R,) float64 cell size of each room
    grids: tuple[Grid, ...]  # (R,) each room's grid

    @property
    def lattice_size(self) -> int:
        return int(self.lattice.shape[1])

    def plan_room(self, base: torch.Tensor) -> torch.Tensor:
        """Room of each plan key."""
        return torch.div(base, self.lattice_size, rounding_mode="floor")

    @property
    def static(self) -> bool:
        """The cue of every episode is the same at every step (``stimulus="centre"``, or no cue network)."""
        return bool(torch.all(self.cue_base == self.cue_base[:, :1]))

    def cue_index(self, idx: torch.Tensor) -> torch.Tensor:
        """``(B, H, S)`` lattice rows of episodes ``idx``."""
        return self.cue_base[idx][:, :, None] + self.cell_base[None, None, :]

    def demo_of(self, idx: torch.Tensor, *, summed: bool = False) -> Visitations:
        """Demonstrated counts of episodes ``idx`` per step: states, exits ``(H, B, ny, nx)`` (``summed``:
        over the steps, ``(B, ny, nx)``)."""
        b, (h, ny, nx, s) = idx.shape[0], (self.horizon, self.grid.ny, self.grid.nx, self.grid.n_states)
        steps = self.steps[idx].T  # (H, B)
        states = torch.zeros(h, b, s, dtype=torch.float64)
        ok = steps >= 0
        states[(*ok.nonzero(as_tuple=True), steps[ok])] = 1.0
        exits = torch.zeros(h, b, s, dtype=torch.float64)
        last = self.last[idx]
        exits[last, torch.arange(b), self.steps[idx, last]] = 1.0
        st, ex = states.reshape(h, b, ny, nx), exits.reshape(h, b, ny, nx)
        if summed:
            st, ex = st.sum(dim=0), ex.sum(dim=0)
        return Visitations(st, ex, self.moves[idx])

    def __len__(self) -> int:
        return int(self.start.shape[0])


def seconds_per_step(demos: Sequence[Demo], dt: float) -> float:
    """Mean wall seconds per model step (move or exit) of ``demos``: ``dt / (1 - p_stay)`` (stay model)."""
    return float(dt / (1.0 - stay_probability(demos)))


def demo_cue(d: Demo, spec: FeatureSpec, horizon: int) -> CueTrack:
    """The cue of ``d`` at the wall time of each of ``horizon`` model steps."""
    return episode_cue(d.stimulus, spec.step_times(d.t0, horizon), spec)


def rooms_of(demos: Sequence[Demo], grid: Grid) -> tuple[tuple[Grid, ...], np.ndarray]:
    """The distinct room grids of ``demos`` (sorted by size; ``grid`` for a demo without one) and each
    demo's index among them; every grid must have ``grid``'s shape."""
    grids = [d.grid or grid for d in demos]
    bad = [d.episode_id for d, g in zip(demos, grids, strict=True) if (g.nx, g.ny) != (grid.nx, grid.ny)]
    if bad:
        raise DemoError(f"{bad[0]}: its grid is not {grid.nx} x {grid.ny} cells; load rooms of one shape")
    rooms = sorted(set(grids), key=lambda g: (g.room_size_xy, g.cell_size_m))
    index = {g: i for i, g in enumerate(rooms)}
    return tuple(rooms), np.array([index[g] for g in grids], dtype=np.int64)


def demo_steps(demos: Sequence[Demo], grid: Grid, horizon: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``steps, acts (N, H)`` (state and action of each step, -1 after the exit) and ``moves (N, 2)``
    (demonstrated moves per type) of ``demos``; a state off ``grid`` is refused."""
    n = len(demos)
    steps = np.full((n, horizon), -1, dtype=np.int64)
    acts = np.full((n, horizon), -1, dtype=np.int64)
    moves = np.zeros((n, 2))
    for i, d in enumerate(demos):
        if d.states.max(initial=0) >= grid.n_states:
            raise DemoError(
                f"{d.episode_id}: a state index lies outside the {grid.nx} x {grid.ny} grid; re-make the demo"
            )
        k = min(len(d.states), horizon)
        steps[i, :k] = d.states[:k]
        acts[i, :k] = [*d.moves.tolist(), EXIT][:k]
        np.add.at(moves[i], MOVE_TYPE[d.moves[: k - 1]], 1.0)
    return steps, acts, moves


def demo_fields(demos: Sequence[Demo], grid: Grid, horizon: int) -> dict[str, torch.Tensor]:
    """The demonstrated-decision fields every tensor set shares: ``start, steps, acts, last, moves,
    n_actions`` (:func:`demo_steps`)."""
    steps, acts, moves = demo_steps(demos, grid, horizon)
    return {
        "start": torch.as_tensor([int(d.states[0]) for d in demos], dtype=torch.long),
        "steps": torch.as_tensor(steps),
        "acts": torch.as_tensor(acts),
        "last": torch.as_tensor([min(d.n_moves, horizon - 1) for d in demos], dtype=torch.long),
        "moves": torch.as_tensor(moves),
        "n_actions": torch.as_tensor([d.n_moves + 1 for d in demos], dtype=torch.float64),
    }


def encode(demos: Sequence[Demo], grid: Grid, spec: FeatureSpec, horizon: int) -> DemoTensors:
    """Stack ``demos`` (each on its own room's grid, all of ``grid``'s shape) into tensors."""
    if not demos:
        raise DemoError("no demonstrations to encode; check the dataset has episodes in the chosen tiers")
    n = len(demos)
    rooms, room_of = rooms_of(demos, grid)
    fields = demo_fields(demos, grid, horizon)
    base = np.zeros((n, horizon), dtype=np.int64)
    zero = CueState(np.zeros((1, 2), dtype=np.int64), np.zeros(1, dtype=np.int64))
    cell_base = lattice_index(grid, zero, spec)[0]  # the cell's part of every lattice index
    lat = lattice_inputs(grid, spec)
    for i, d in enumerate(demos):
        room = rooms[room_of[i]]
        state = cue_state(room, demo_cue(d, spec, horizon), spec)
        base[i] = lattice_index(room, state, spec)[:, 0] - cell_base[0] + room_of[i] * len(lat)
    cells = {
        name: torch.as_tensor(np.stack([cell_inputs(g, spec.inputs(name)) for g in rooms]))
        for name in ("reward", "reward_cell", "exit")
        if spec.inputs(name) and not spec.is_cue_network(name)
    }
    return DemoTensors(
        grid=grid,
        spec=spec,
        horizon=horizon,
        lattice=torch.as_tensor(np.stack([lattice_inputs(g, spec) for g in rooms])),
        cue_base=torch.as_tensor(base),
        cell_base=torch.as_tensor(cell_base),
        cells=cells,
        **fields,
        room_of=torch.as_tensor(room_of),
        cell_m=torch.as_tensor([g.cell_size_m for g in rooms], dtype=torch.float64),
        grids=rooms,
    )


def stay_probability(demos: Sequence[Demo]) -> float:
    """Share of 0.1 s steps spent in the same cell: ``sum stays / sum steps`` (clipped into (0, 1))."""
    stays = sum(d.n_stays for d in demos)
    steps = sum(d.n_steps for d in demos)
    return float(np.clip(stays / max(steps, 1), 1e-3, 1 - 1e-3))
