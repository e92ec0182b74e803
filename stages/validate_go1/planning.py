"""The policy artifact as the robot's decision maker, on the room's grid with the cells the robot found
blocked.

:meth:`PolicyPlanner.decide` is the team's contract C (``Decision``: ``stop``, ``p_exit``, ``waypoints``,
``next_xy``) computed from the policy's own reward: the robot's cue now (the light positions it has seen,
through ``stages.common.nav.belief`` with the policy's own cue spec, snapped as in training by
``stages.common.nav.reward_features.cue_state``) gives ``Policy.rewards`` (for a policy trained on the
sightings stream, contract B, the robot's own detections as :class:`Sightings` give
``Policy.observation_rewards``), held for every step of a finite-horizon
soft value iteration (as ``Policy.plan`` does). The moves are those of
:func:`~stages.validate_go1.occupancy.blocked_next_states`: no move enters a cell the robot's range map
(:mod:`~stages.validate_go1.mapping`) found blocked. ``stop`` is the soft policy's most likely action at
the robot's cell being EXIT, ``p_exit`` that action's probability, ``waypoints`` the greedy path from the
robot's cell until it exits, ``next_xy`` the next cell's centre (None when it stops). The value iteration
is cached per plan and blocked map: deciding again costs one lookup and a rollout until either changes;
a new one writes into the arrays of one no longer used (a sightings policy's earlier plan, or an entry of
a cleared cache), so planning touches no fresh memory.

**When a sightings policy plans** (:meth:`PolicyPlanner.plan_time`): as training replans
(``stages.common.nav.reward.epochs``), the assumption of its causal likelihood. Decision epochs
fall every ``replan_steps`` model steps of ``seconds_per_step`` from the episode's start; the first plan is
made when the robot first asks (its first sighting), and a new one at the first epoch at which an in-view
sighting arrived since the last plan, from the sightings up to that epoch (ages counted to it). Between
plans the robot follows the plan in force: its Q tables give the next cell from any cell it is in (one
planner per episode, asked in time order). A circle-cue policy plans when its snapped cue changes.

``ablate`` replaces the learned reward as the check that the learned part decides: ``zeros`` sets the
state and exit rewards of every cell to 0 (only the learned move costs remain); ``random`` draws them once
per episode, per cell, from normals with the mean and spread of the learned rewards at the first cue seen
(``default_rng(seed)``).

:meth:`PolicyPlanner.plan` (the cells until exit) serves the hybrid baseline ``policy+approach``.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from stages.common.nav.belief import CueSpec, CueTrack
from stages.common.nav.mdp import EXIT, N_ACTIONS, Grid
from stages.common.nav.policy import Policy, rollout, soft_value_iteration
from stages.common.nav.reward_features import CueState, cue_state
from stages.validate_go1.config import ABLATIONS
from stages.validate_go1.occupancy import Box, blocked_cells, blocked_next_states

__all__ = ["ABLATIONS", "Decision", "PolicyPlanner", "Seen"]

_Tables = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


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
        # per plan: Q, V and the value iteration's exponentials and their sums (the soft policy's terms)
        self._cache: dict[tuple[int, ...], _Tables] = {}
        self._spare: _Tables | None = None  # the tables of a plan no longer used
        self._plan: tuple[int, float, int] | None = None  # sightings: (plan number, its time, sightings)
        self._epoch_checked = -1
        self._plan_rewards: tuple[int, np.ndarray, np.ndarray] | None = None
        sightings = self.policy.feature_kind == "sightings"
        self._replan_s = (
            self.policy.features.sightings.replan_steps * self.policy.seconds_per_step if sightings else 0.0
        )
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
        self._retire()

    def _retire(self) -> None:
        """Empty the value-iteration cache, keeping one entry's arrays for the next value iteration to
        write into (``soft_value_iteration(out=...)``: fresh arrays cost more in page faults than the
        arithmetic). Nothing outside the planner holds them: decisions and exit masses are copies."""
        if self._cache:
            self._spare = next(iter(self._cache.values()))
        self._cache.clear()

    @property
    def replan_s(self) -> float:
        """Seconds between a sightings policy's decision epochs (``replan_steps`` x ``seconds_per_step``)."""
        return self._replan_s

    def plan_time(self, seen: Seen, now: float) -> tuple[int, float]:
        """``(number, time)`` of a sightings policy's plan in force at ``now`` (module doc), making a new
        one when an epoch since the last brought a new in-view sighting."""
        if self._plan is None:
            self._plan = (0, float(now), bisect_right(seen.t, now))
        epoch = math.floor(now / self.replan_s + 1e-9)
        if epoch > max(self._epoch_checked, math.floor(self._plan[1] / self.replan_s + 1e-9)):
            self._epoch_checked = epoch
            at = epoch * self.replan_s
            n = bisect_right(seen.t, at)
            if n > self._plan[2]:
                self._plan = (self._plan[0] + 1, at, n)
        return self._plan[0], self._plan[1]

    def _learned(self, seen: Seen, now: float) -> tuple[np.ndarray, np.ndarray]:
        """``r, e (S,)`` of the learned reward: from the sightings stream for a sightings policy (contract
        B, ``Policy.observation_rewards``), else from the snapped cue (``Policy.rewards``)."""
        if self.policy.feature_kind == "sightings":
            number, at = self.plan_time(seen, now)
            if self._plan_rewards is None or self._plan_rewards[0] != number:
                learned: Any = self.policy  # Policy.observation_rewards: format 3 (contract C)
                r, e = learned.observation_rewards(self.grid, seen.sightings(), at)
                self._plan_rewards = (number, np.asarray(r, np.float64), np.asarray(e, np.float64))
            return self._plan_rewards[1], self._plan_rewards[2]
        state = self._state(seen, now)
        r, e = self.policy.rewards(self.grid, CueState(state.u[-1:], state.bin[-1:]))
        return np.asarray(r[-1], dtype=np.float64), np.asarray(e[-1], dtype=np.float64)

    def _rewards(self, seen: Seen, now: float) -> tuple[np.ndarray, np.ndarray]:
        r, e = self._learned(seen, now)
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
        sightings policy the number of its plan in force (:meth:`plan_time`)."""
        if self.policy.feature_kind == "sightings":
            return (self.plan_time(seen, now)[0],)
        state = self._state(seen, now)
        key = (int(state.u[-1, 0]), int(state.u[-1, 1]), int(state.bin[-1]))
        if getattr(self.policy, "decide", None) is not None and self.ablate == "none":
            return (*key, int(now * 2))  # the artifact's own decide may read more than the snapped cue
        return key

    def _move_costs(self) -> np.ndarray:
        costs = getattr(self.policy, "move_costs", None)  # per metre times the move's length (format 3)
        return np.asarray(costs(self.grid) if costs is not None else self.policy.move_cost)

    def _qv(self, seen: Seen, now: float) -> tuple[np.ndarray, np.ndarray]:
        """``Q (H, S, 9)`` and ``V (H + 1, S)`` for what was seen by ``now`` (cached per
        :meth:`state_key`; cleared when the blocked map changes)."""
        return self._tables(seen, now)[:2]

    def _tables(self, seen: Seen, now: float) -> _Tables:
        """``Q, V`` and the soft policy's terms ``(H, 9, S)`` and sums ``(H, S)`` (:meth:`_qv`)."""
        key = self.state_key(seen, now)
        if key not in self._cache:
            if len(self._cache) > 64 or self.policy.feature_kind == "sightings":
                self._retire()  # a sightings policy's earlier plans are never in force again
            r, e = self._rewards(seen, now)
            h, n = self.policy.horizon, self.grid.n_states
            got, self._spare = self._spare, None
            if got is None:
                got = (
                    np.empty((h, n, N_ACTIONS)),
                    np.empty((h + 1, n)),
                    np.empty((h, N_ACTIONS, n)),
                    np.empty((h, n)),
                )
            soft_value_iteration(r, e, self._move_costs(), self._next, h, out=got[:2], terms=got[2:])
            self._cache[key] = got
        return self._cache[key]

    def decide(self, xy: np.ndarray, seen: Seen, now: float) -> Decision:
        """The decision at the robot's cell ``xy`` from what it has seen by ``now``: for a sightings policy
        the plan in force's (:meth:`plan_time`); for a circle-cue policy the artifact's own
        ``Policy.decide`` (contract C) where its code has it and the reward is not ablated."""
        contract = getattr(self.policy, "decide", None)
        if contract is not None and self.ablate == "none" and self.policy.feature_kind != "sightings":
            got = contract(
                self.room_size, np.asarray(xy, dtype=np.float64), seen.sightings(), now, self.blocked
            )
            return Decision(bool(got.stop), float(got.p_exit), np.asarray(got.waypoints), got.next_xy)
        q, v = self._qv(seen, now)
        start = int(self.grid.state_of(np.asarray(xy, dtype=np.float64).reshape(2)))
        row = q[0, start]
        p_exit = float(np.exp(row[EXIT] - v[0, start])) if np.isfinite(v[0, start]) else 1.0
        cells = self._centres[rollout(q, self._next, start)]
        stop = int(np.argmax(row)) == EXIT
        return Decision(stop, p_exit, cells, None if stop or len(cells) < 2 else cells[1])

    def exit_mass(self, seen: Seen, now: float, waypoints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Where the learned soft policy exits round a plan's end: ``(K, 2)`` centres of the exit cell
        (``waypoints[-1]``, first) and its unblocked neighbours, ``(K,)`` the probability that the soft
        policy (``pi_t(a | s) = exp(Q_t(s, a) - V_t(s))``, the same learned Q as :meth:`decide`) started at
        the plan's first cell (``waypoints[0]``) exits at each of them within the horizon."""
        q, _, terms, totals = self._tables(seen, now)
        start = int(self.grid.state_of(np.asarray(waypoints[0], dtype=np.float64).reshape(2)))
        mass = exit_distribution(q, self._next, start, terms=(terms, totals))
        s = int(self.grid.state_of(np.asarray(waypoints[-1], dtype=np.float64).reshape(2)))
        iy, ix = divmod(s, self.grid.nx)
        near = [
            (iy + dy) * self.grid.nx + ix + dx
            for dy, dx in ((0, 0), *((a, b) for a in (-1, 0, 1) for b in (-1, 0, 1) if a or b))
            if 0 <= ix + dx < self.grid.nx and 0 <= iy + dy < self.grid.ny
        ]
        cells = np.asarray([c for c in near if c == s or not self.blocked[c]], dtype=np.int64)
        return self._centres[cells], mass[cells]

    def plan(self, start_xy: np.ndarray, seen: Seen, now: float) -> np.ndarray:
        """``(K, 2)`` cell centres from the start's cell until the greedy policy exits."""
        return self.decide(start_xy, seen, now).waypoints


def exit_distribution(
    q: np.ndarray,
    next_states: np.ndarray,
    start: int,
    *,
    terms: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """``(S,)``: the probability that the soft policy of ``Q (H, S, 9)`` started at ``start`` exits at each
    state within the horizon (its state distribution carried forward step by step, the exit's share of each
    state's mass kept where it is). ``terms``: the value iteration's exponentials ``(H, 9, S)`` and their
    sums ``(H, S)`` of this ``Q`` (``soft_value_iteration(terms=...)``): when every sum is finite (no shift
    was NaN or +inf) the policy is their quotient, the same numbers as from ``Q`` without an exponential."""
    horizon, n_states, _ = q.shape
    n_moves = next_states.shape[1]
    if terms is not None and np.isfinite(terms[1]).all():
        w, sums = terms
        scale = np.where(sums > 0, sums, 1.0)
        buf = np.empty((w.shape[1], n_states))

        def policy_at(t: int) -> np.ndarray:  # (9, S)
            return np.asarray(np.divide(w[t], scale[t], out=buf))

    else:
        p = _soft_policy(q)

        def policy_at(t: int) -> np.ndarray:
            return np.asarray(p[t].T)

    # Each move's sources per target (at most a few: the cell behind, the cell itself at an edge), in the
    # order np.bincount would add them: a step takes each source's mass times its move's probability (the
    # same products) and gathers them per target, slot by slot (a move's terms added to 0.0 source by
    # source, the moves' sums to 0.0 move by move: 0.0 + x is x for the first slot's terms, all >= 0).
    empty = n_states * n_moves  # the index of a 0.0 after the (moves, S) products: an empty slot's
    slots: list[np.ndarray] = []  # (moves, S) flat indices into the products, one array per slot
    for a in range(n_moves):
        (src,) = np.nonzero(next_states[:, a] >= 0)
        dst = next_states[src, a]
        order = np.argsort(dst, kind="stable")  # each target's sources together, in source order
        first = np.searchsorted(dst[order], dst[order])  # where each one's target's group starts
        rank = np.empty(len(src), dtype=np.int64)  # how many earlier sources share each one's target
        rank[order] = np.arange(len(src)) - first
        for k in range(int(rank.max(initial=-1)) + 1):
            if k == len(slots):
                slots.append(np.full((n_moves, n_states), empty))
            mine = rank == k
            slots[k][a, dst[mine]] = a * n_states + src[mine]
    here = np.zeros(n_states)
    here[start] = 1.0
    out = np.zeros(n_states)
    moved = np.zeros(empty + 1)
    products = moved[:empty].reshape(n_moves, n_states)
    for t in range(horizon):
        pt = policy_at(t)
        out += here * pt[EXIT]
        np.multiply(here, pt[:n_moves], out=products)
        into = moved[slots[0]] if slots else np.zeros((n_moves, n_states))
        for sources in slots[1:]:
            into += moved[sources]
        np.add.reduce(into, axis=0, out=here)  # row by row, as 0.0 += each move's did (terms >= 0)
    return out


def _soft_policy(q: np.ndarray) -> np.ndarray:
    """``pi (H, S, 9)`` of ``Q``: ``exp(Q - shift)`` (NaN and infinities replaced), over its row sum."""
    top = q[:, :, :1].copy()  # q.max(axis=2, keepdims=True), move by move (a max is exact in any order)
    for a in range(1, q.shape[2]):
        np.maximum(top, q[:, :, a : a + 1], out=top)
    with np.errstate(invalid="ignore", over="ignore"):
        p = np.subtract(q, np.where(np.isfinite(top), top, 0.0))
        np.exp(p, out=p)
        if np.isnan(top).any() or np.isposinf(top).any():  # else p lies in [0, 1]: nothing to replace
            p = np.nan_to_num(p, copy=False)
        total = p.sum(axis=2, keepdims=True)
        p /= np.where(total > 0, total, 1.0)
    return np.asarray(p)
