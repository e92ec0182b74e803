"""The policy artifact as the robot's decision maker, on the room's grid with the cells the robot found
blocked.

:meth:`PolicyPlanner.decide` is the team's contract C (``Decision``: ``stop``, ``p_exit``, ``waypoints``,
``next_xy``) computed from the policy's own reward: the robot's cue now (the light positions it has seen,
through ``stages.common.nav.cue`` with the policy's own cue spec, snapped as in training by
``stages.common.nav.features.cue_state``) gives ``Policy.rewards`` (for a policy trained on the
sightings stream, contract B, the robot's own detections as :class:`Sightings` give
``Policy.observation_rewards``), held for every step of a finite-horizon
soft value iteration (as ``Policy.plan`` does). The moves are those of
:func:`~stages.validate_go1.occupancy.blocked_next_states`: no move enters a cell the robot's range map
(:mod:`~stages.validate_go1.mapping`) found blocked. ``stop`` is the soft policy's most likely action at
the robot's cell being EXIT, ``p_exit`` that action's probability, ``waypoints`` the greedy path from the
robot's cell until it exits, ``next_xy`` the next cell's centre (None when it stops). The value iteration
is cached per snapped cue and blocked map: deciding every tick costs one lookup until either changes.

``ablate`` replaces the learned reward as the check that the learned part decides: ``zeros`` sets the
state and exit rewards of every cell to 0 (only the learned move costs remain); ``random`` draws them once
per episode, per cell, from normals with the mean and spread of the learned rewards at the first cue seen
(``default_rng(seed)``).

:meth:`PolicyPlanner.plan` (the cells until exit) serves the hybrid baseline ``policy+approach``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from stages.common.nav.cue import CueSpec, CueTrack
from stages.common.nav.features import CueState, cue_state
from stages.common.nav.mdp import EXIT, Grid
from stages.common.nav.policy import Policy, rollout, soft_value_iteration
from stages.validate_go1.config import ABLATIONS
from stages.validate_go1.occupancy import Box, blocked_cells, blocked_next_states

__all__ = ["ABLATIONS", "Decision", "PolicyPlanner", "Seen"]


class Seen(Protocol):
    """What the robot has seen: its sightings' times, the cue at a time, and the sightings stream."""

    @property
    def t(self) -> Sequence[float]: ...

    def cue(self, now: float) -> CueTrack: ...

    def sightings(self) -> Any: ...


@dataclass(frozen=True)
class Decision:
    """The learned policy's decision at the robot's cell (module doc; contract C)."""

    stop: bool
    p_exit: float
    waypoints: np.ndarray  # (K, 2) cell centres from the robot's cell until the exit, m
    next_xy: np.ndarray | None


@dataclass
class PolicyPlanner:
    """Decides with ``policy`` in a ``room_size`` room (module doc)."""

    policy: Policy
    room_size: tuple[float, float]
    obstacles: tuple[Box, ...] = ()
    ablate: str = "none"
    seed: int = 0
    grid: Grid = field(init=False)

    def __post_init__(self) -> None:
        if self.ablate not in ABLATIONS:
            raise ValueError(f"planner: ablate {self.ablate!r}; use one of {', '.join(ABLATIONS)}")
        self.grid = self.policy.grid(self.room_size)
        self._centres = self.grid.centres()
        self._cache: dict[tuple[int, ...], np.ndarray] = {}
        self._random: tuple[np.ndarray, np.ndarray] | None = None
        self.blocked: np.ndarray = np.zeros(0, dtype=bool)
        self.set_blocked(blocked_cells(self.grid, self.obstacles))

    @property
    def cue_spec(self) -> CueSpec:
        """The observation model's settings the policy was trained with."""
        return self.policy.features.cue

    def set_blocked(self, blocked: np.ndarray) -> None:
        """Cells of the policy's grid no move may enter (``(S,)`` bool), e.g. from the range map."""
        blocked = np.asarray(blocked, dtype=bool).reshape(self.grid.n_states)
        if np.array_equal(blocked, self.blocked):
            return
        self.blocked = blocked
        self._next = blocked_next_states(self.grid, blocked)
        self._cache.clear()

    def _learned(self, seen: Seen, now: float, state: CueState) -> tuple[np.ndarray, np.ndarray]:
        """``r, e (S,)`` of the learned reward: from the sightings stream for a sightings policy (contract
        B, ``Policy.observation_rewards``), else from the snapped cue (``Policy.rewards``)."""
        if self.policy.feature_kind == "sightings":
            learned: Any = self.policy  # Policy.observation_rewards: format 3 (contract C)
            r, e = learned.observation_rewards(self.grid, seen.sightings(), now)
            return np.asarray(r, dtype=np.float64), np.asarray(e, dtype=np.float64)
        r, e = self.policy.rewards(self.grid, state)
        return np.asarray(r[-1], dtype=np.float64), np.asarray(e[-1], dtype=np.float64)

    def _rewards(self, seen: Seen, now: float, state: CueState) -> tuple[np.ndarray, np.ndarray]:
        r, e = self._learned(seen, now, state)
        if self.ablate == "zeros":
            return np.zeros_like(r), np.zeros_like(e)
        if self.ablate == "random":
            if self._random is None:
                z = np.random.default_rng(self.seed).standard_normal((2, r.shape[0]))
                self._random = (r.mean() + r.std() * z[0], e.mean() + e.std() * z[1])
            return self._random
        return r, e

    @property
    def cell_size(self) -> float:
        return float(self.grid.cell_size_m)

    def _state(self, seen: Seen, now: float) -> CueState:
        return cue_state(self.grid, seen.cue(now), self.policy.features)

    def state_key(self, seen: Seen, now: float) -> tuple[int, ...]:
        """When to decide again: the snapped cue (cell ``ix, iy`` and spread bin) the learned reward of a
        cue policy depends on, with the half second when it decides with its own ``Policy.decide``; for a
        sightings policy the half second alone (a decision every 0.5 s, not every sighting)."""
        if self.policy.feature_kind == "sightings":
            return (int(now * 2),)  # every half second, not every sighting (each costs a reward map)
        state = self._state(seen, now)
        key = (int(state.u[-1, 0]), int(state.u[-1, 1]), int(state.bin[-1]))
        if getattr(self.policy, "decide", None) is not None and self.ablate == "none":
            return (*key, int(now * 2))  # the artifact's own decide may read more than the snapped cue
        return key

    def _move_costs(self) -> np.ndarray:
        costs = getattr(self.policy, "move_costs", None)  # per metre times the move's length (format 3)
        return np.asarray(costs(self.grid) if costs is not None else self.policy.move_cost)

    def _q(self, seen: Seen, now: float) -> np.ndarray:
        """``Q (H, S, 9)`` for what was seen by ``now`` (cached per :meth:`state_key`; cleared when the
        blocked map changes)."""
        key = self.state_key(seen, now)
        if key not in self._cache:
            if len(self._cache) > 64:
                self._cache.clear()
            state = self._state(seen, now)
            r, e = self._rewards(seen, now, CueState(state.u[-1:], state.bin[-1:]))
            horizon = self.policy.horizon
            self._cache[key] = soft_value_iteration(r, e, self._move_costs(), self._next, horizon)[0]
        return self._cache[key]

    def decide(self, xy: np.ndarray, seen: Seen, now: float) -> Decision:
        """The decision at the robot's cell ``xy`` from what it has seen by ``now``: the policy's own
        ``Policy.decide`` (contract C) where the artifact's code has it and the reward is not ablated."""
        contract = getattr(self.policy, "decide", None)
        if contract is not None and self.ablate == "none":
            got = contract(
                self.room_size, np.asarray(xy, dtype=np.float64), seen.sightings(), now, self.blocked
            )
            return Decision(bool(got.stop), float(got.p_exit), np.asarray(got.waypoints), got.next_xy)
        q = self._q(seen, now)
        start = int(self.grid.state_of(np.asarray(xy, dtype=np.float64).reshape(2)))
        row = q[0, start]
        top = float(row.max())
        p = np.exp(row - top)
        p_exit = float(p[EXIT] / p.sum()) if np.isfinite(top) else 1.0
        cells = self._centres[rollout(q, self._next, start)]
        stop = int(np.argmax(row)) == EXIT
        return Decision(stop, p_exit, cells, None if stop or len(cells) < 2 else cells[1])

    def plan(self, start_xy: np.ndarray, seen: Seen, now: float) -> np.ndarray:
        """``(K, 2)`` cell centres from the start's cell until the greedy policy exits."""
        return self.decide(start_xy, seen, now).waypoints
