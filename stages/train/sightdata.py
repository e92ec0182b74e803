"""Demonstrations as tensors for the sightings reward and the fitted rules: one plan per decision epoch.

Each episode's model steps are mapped to decision epochs (``stages.common.nav.reward.epochs``:
step 0, then every ``replan_steps`` steps when a new in-view sighting arrived); a plan holds the
observation state of its epoch for every later step, which is what the causal likelihood
(``stages.train.causal``) needs: ``cue_base[n, t]`` is the index of the plan in force at step ``t``
(plans are per episode, never shared). Per plan: the inputs of the sightings network
(:class:`~stages.common.nav.reward.PlanInputs`, flies padded to the most shown in the data,
``shown`` marks the real ones) and, for the rules (``stages.train.rules``), each rule's target point per
fly at the epoch (``targets``: computed here from the same in-view sightings, ``stages.train.rules``).
Rooms: every episode's grid has the same shape; the offset lattice and the wall inputs are kept per room.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from stages.common.nav.mdp import Grid
from stages.common.nav.reward import (
    SightingSpec,
    cell_index,
    epochs,
    offset_table,
    plan_inputs,
    sighting_index,
    wall_inputs,
)
from stages.train.data import demo_fields, rooms_of
from stages.train.demos import Demo
from stages.train.errors import DemoError
from stages.train.rules import RULES, rule_targets

__all__ = ["SightTensors", "encode_sightings", "plan_steps"]


@dataclass(frozen=True)
class SightTensors:
    """``N`` episodes, ``P`` plans, ``R`` rooms, ``F`` flies (padded), ``M`` sightings per fly."""

    grid: Grid
    spec: SightingSpec
    seconds_per_step: float
    horizon: int
    cue_base: torch.Tensor  # (N, H) plan in force at each step
    plan_step: torch.Tensor  # (P,) the model step of each plan's epoch
    plan_episode: torch.Tensor  # (P,)
    plan_room: torch.Tensor  # (P,)
    rows: torch.Tensor  # (P, F, M) each sighting's part of a lattice row (plus room * L)
    tf: torch.Tensor  # (P, F, M, 2) float32 times
    mask: torch.Tensor  # (P, F, M) bool
    count: torch.Tensor  # (P, F, 2) float32
    shown: torch.Tensor  # (P, F) bool
    targets: dict[str, torch.Tensor]  # rule -> (P, F, 2) float64 metres
    target_ok: dict[str, torch.Tensor]  # rule -> (P, F) bool
    table: torch.Tensor  # (R, L, 3) float32 phi inputs per room
    walls: torch.Tensor  # (R, S, 1) float32
    cells: torch.Tensor  # (S,) each cell's part of a lattice row
    centres: torch.Tensor  # (R, S, 2) float64 cell centres
    cell_m: torch.Tensor  # (R,) float64
    room_of: torch.Tensor  # (N,)
    grids: tuple[Grid, ...]
    start: torch.Tensor  # (N,)
    steps: torch.Tensor  # (N, H)
    acts: torch.Tensor  # (N, H)
    last: torch.Tensor  # (N,)
    moves: torch.Tensor  # (N, 2)
    n_actions: torch.Tensor  # (N,)

    static = False

    def __len__(self) -> int:
        return int(self.start.shape[0])

    def plan_cell_m(self, base: torch.Tensor) -> torch.Tensor:
        return self.cell_m[self.plan_room[base]]

    @property
    def lattice_size(self) -> int:
        return int(self.table.shape[1])


def plan_steps(d: Demo, spec: SightingSpec, seconds_per_step: float, horizon: int) -> np.ndarray:
    """``(H,)`` the epoch (model step of the plan in force) of each of ``d``'s model steps."""
    times = d.t0 + seconds_per_step * np.arange(horizon)
    return epochs(d.seen.t, times, spec.replan_steps, min(d.n_moves, horizon - 1))


def encode_sightings(
    demos: Sequence[Demo], grid: Grid, spec: SightingSpec, seconds_per_step: float, horizon: int
) -> SightTensors:
    """Stack ``demos`` (each on its room's grid, all of ``grid``'s shape) into :class:`SightTensors`."""
    if not demos:
        raise DemoError("no demonstrations to encode; check the dataset has episodes in the chosen tiers")
    rooms, room_of = rooms_of(demos, grid)
    n, n_f = len(demos), max(d.sightings.n_flies if d.sightings else 1 for d in demos)
    tables = [offset_table(g, spec) for g in rooms]
    size = tables[0].shape[0]
    plan_of = np.zeros((n, horizon), dtype=np.int64)
    per_plan: list[tuple[int, int, object]] = []
    rule_rows: dict[str, list[np.ndarray]] = {r: [] for r in RULES}
    ok_rows: dict[str, list[np.ndarray]] = {r: [] for r in RULES}
    for i, d in enumerate(demos):
        room = rooms[room_of[i]]
        epoch_of = plan_steps(d, spec, seconds_per_step, horizon)
        seen, shown = d.seen, d.sightings.n_flies if d.sightings else 1
        for tau in np.unique(epoch_of):
            now = d.t0 + seconds_per_step * float(tau)
            plan_of[i, epoch_of == tau] = len(per_plan)
            inputs = plan_inputs(seen, now, room, spec, n_f)
            here = room.centres()[d.states[min(int(tau), len(d.states) - 1)]]
            targets, ok = rule_targets(seen, now, here, d.goal_xy, n_f)
            for r in RULES:
                rule_rows[r].append(targets[r])
                ok_rows[r].append(ok[r])
            per_plan.append((i, int(tau), (inputs, shown)))
    n_p = len(per_plan)
    rows = np.zeros((n_p, n_f, spec.max_per_fly), dtype=np.int64)
    tf = np.zeros((n_p, n_f, spec.max_per_fly, 2), dtype=np.float32)
    mask = np.zeros((n_p, n_f, spec.max_per_fly), dtype=bool)
    count = np.zeros((n_p, n_f, 2), dtype=np.float32)
    shown_m = np.zeros((n_p, n_f), dtype=bool)
    for p, (i, _, payload) in enumerate(per_plan):
        inputs, shown = payload  # type: ignore[misc]
        rows[p] = sighting_index(inputs.q, rooms[room_of[i]], spec) + room_of[i] * size
        tf[p], mask[p], count[p] = inputs.tf, inputs.mask, inputs.count
        shown_m[p, :shown] = True
    episode = np.array([i for i, _, _ in per_plan], dtype=np.int64)
    return SightTensors(
        grid=grid,
        spec=spec,
        seconds_per_step=seconds_per_step,
        horizon=horizon,
        cue_base=torch.as_tensor(plan_of),
        plan_step=torch.as_tensor([t for _, t, _ in per_plan], dtype=torch.long),
        plan_episode=torch.as_tensor(episode),
        plan_room=torch.as_tensor(room_of[episode]),
        rows=torch.as_tensor(rows),
        tf=torch.as_tensor(tf),
        mask=torch.as_tensor(mask),
        count=torch.as_tensor(count),
        shown=torch.as_tensor(shown_m),
        targets={r: torch.as_tensor(np.stack(v)) for r, v in rule_rows.items()},
        target_ok={r: torch.as_tensor(np.stack(v)) for r, v in ok_rows.items()},
        table=torch.as_tensor(np.stack(tables)),
        walls=torch.as_tensor(np.stack([wall_inputs(g) for g in rooms])),
        cells=torch.as_tensor(cell_index(grid, spec)),
        centres=torch.as_tensor(np.stack([g.centres() for g in rooms])),
        cell_m=torch.as_tensor([g.cell_size_m for g in rooms], dtype=torch.float64),
        room_of=torch.as_tensor(room_of),
        grids=rooms,
        **demo_fields(demos, grid, horizon),
    )
