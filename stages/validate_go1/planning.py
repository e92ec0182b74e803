"""The policy artifact as the navigator's planner, on the room's map with its obstacles blocked.

``PolicyPlanner.plan(start, cue)`` is ``stages.common.nav.policy.Policy.plan`` with one change: the moves
of the soft value iteration are those of :func:`~stages.validate_go1.occupancy.blocked_next_states`, so no
plan enters a cell overlapping a box grown by the body's half width. As in ``Policy.plan``, the robot's
cue now (the light positions it has seen, through ``stages.common.nav.cue`` with the policy's own cue
spec, snapped as in training by ``stages.common.nav.features.cue_state``) gives the learned reward, held
for every step of the plan; the navigator replans as more is seen. The greedy policy's cells until it
exits are the plan.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from stages.common.nav.cue import CueSpec, CueTrack
from stages.common.nav.features import cue_state
from stages.common.nav.mdp import Grid
from stages.common.nav.policy import Policy, rollout, soft_value_iteration
from stages.validate_go1.occupancy import Box, blocked_cells, blocked_next_states

__all__ = ["PolicyPlanner"]


@dataclass
class PolicyPlanner:
    """Plans with ``policy`` in a ``room_size`` room with ``obstacles`` (module doc)."""

    policy: Policy
    room_size: tuple[float, float]
    obstacles: tuple[Box, ...] = ()
    grid: Grid = field(init=False)

    def __post_init__(self) -> None:
        self.grid = self.policy.grid(self.room_size)
        self.blocked = blocked_cells(self.grid, self.obstacles)
        self._next = blocked_next_states(self.grid, self.blocked)
        self._centres = self.grid.centres()

    @property
    def cue_spec(self) -> CueSpec:
        """The observation model's settings the policy was trained with."""
        return self.policy.features.cue

    def plan(self, start_xy: np.ndarray, cue: CueTrack) -> np.ndarray:
        """``(K, 2)`` cell centres from the start's cell until the greedy policy exits, for the cue now
        (``cue``: one row)."""
        state = cue_state(self.grid, cue, self.policy.features)
        r, e = self.policy.rewards(self.grid, state)
        q, _ = soft_value_iteration(r[-1], e[-1], self.policy.move_cost, self._next, self.policy.horizon)
        start = int(self.grid.state_of(np.asarray(start_xy, dtype=np.float64).reshape(2)))
        cells: np.ndarray = self._centres[rollout(q, self._next, start)]
        return cells
