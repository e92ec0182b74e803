"""Held-out evaluation of every model on the same episodes with the same success function.

Every model walks the held-out episode from the human's start cell, one model step at a time; step ``t``
happens at wall time ``t0 + t * seconds_per_step`` (the stay model) and sees the cue as it was then
(``stages.common.nav.belief``: nothing later, nothing from the goal):

- ``irl``: the learned reward, greedy; each step decides from the plan in force at that step (the
  sightings' decision epoch, or the circle cue of that step), held for every later step
  (``stages.common.nav.policy``: what the robot does);
- ``bc``: behaviour cloning on the same inputs, greedy;
- ``rule_<name>``: each hand-written rule (``stages.train.rules``: circle_fit, running_mean, latest, near,
  first, oracle_goal) as a fitted model in the same soft planner, greedy, scored like IRL;
- ``uniform``: uniformly random actions (moves into walls excluded), ``samples`` walks;
- ``humans``: the held-out person's own walk.

Success: the end point (the exit cell's centre; for humans their last recorded position) within
``success_radius_m`` of the true goal; ``strategy_success`` (simulated people, whose truth gives where each
meant to end): within the same radius of that strategy point. Final distance in metres. Human-likeness:
DTW (mean matched distance) and discrete Frechet distance between the model's cell path and the
human's, in metres.
NLL of the human's moves and exit (where a model has a likelihood: ``irl``, ``bc``, the rules,
``uniform`` = ln 9 per decision) on the episodes within the horizon: the same episodes and the same
decisions for every
model. IRL's likelihood is the causal one: decision ``t`` from the plan with the cue of step ``t`` held.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from stages.common.nav.mdp import EXIT, MOVE_TYPE, N_ACTIONS, Grid
from stages.common.nav.policy import Policy
from stages.train.bc import BCModel
from stages.train.demos import Demo
from stages.train.model import RewardModel
from stages.train.rules import RULES
from stages.train.similarity import dtw, frechet
from stages.train.softvi import soft_values

__all__ = [
    "MODELS",
    "RULE_MODELS",
    "CausalPlans",
    "EpisodeResult",
    "EvalSettings",
    "Scorers",
    "as_policy",
    "causal_plans",
    "evaluate",
]

#: Every model of the comparison, in report order.
RULE_MODELS = tuple(f"rule_{r}" for r in RULES)
MODELS = ("irl", "bc", *RULE_MODELS, "uniform", "humans")


@dataclass(frozen=True, kw_only=True)
class EvalSettings:
    """How held-out episodes are scored (built by keyword, from ``TrainConfig.eval_settings``)."""

    horizon: int
    success_radius_m: float
    seed: int
    samples: int


@dataclass
class EpisodeResult:
    """One held-out episode: who, which block, and per model its figures (``None`` where undefined)."""

    episode_id: str
    participant: str
    block: str
    scenario: str
    tier: int | None
    scored_nll: bool
    n_actions: int
    n_steps: int
    n_stays: int
    models: dict[str, dict[str, Any]] = field(default_factory=dict)
    paths: dict[str, np.ndarray] = field(default_factory=dict)


def as_policy(model: Any, grid: Grid, horizon: int, spec: Any = None) -> Policy:
    """The numpy planner of ``model`` (what ``miracle export`` writes and the robot loads)."""
    arrays = model.to_arrays()
    networks = {
        name: [
            (arrays[f"{name}/W{i}"].astype(np.float64), arrays[f"{name}/b{i}"].astype(np.float64))
            for i in range(len(net.linears))
        ]
        for name, net in model.mlps().items()
    }
    meta = {
        "features": (spec or model.spec).to_dict(),
        "mdp": {"horizon": horizon},
        "grid": {"cells": max(grid.nx, grid.ny)},
    }
    return Policy(meta=meta, networks=networks, move_cost=arrays["move_cost"].astype(np.float64))


def _uniform_walk(grid: Grid, start: int, horizon: int, rng: np.random.Generator) -> np.ndarray:
    nxt, path = grid.next_states(), [int(start)]
    for _ in range(horizon):
        options = [*np.flatnonzero(nxt[path[-1]] >= 0).tolist(), EXIT]
        a = int(rng.choice(options))
        if a == EXIT:
            break
        path.append(int(nxt[path[-1], a]))
    return np.asarray(path, dtype=np.int64)


@dataclass(frozen=True)
class CausalPlans:
    """Soft values of the plans that hold each distinct cue of each episode (the robot's view at a step).

    ``keys[n] (H,)`` names the plan of episode ``n`` at each step (a row of ``r, e (K, S)`` and of
    ``v (H + 1, K, S)``). The values come from the torch soft value iteration in one batch; the rollout
    and the likelihood read them step by step (``Policy.causal_rollout`` is the same in numpy alone).
    """

    keys: list[np.ndarray]
    r: np.ndarray
    e: np.ndarray
    v: np.ndarray
    move_cost: np.ndarray  # (K, 8) nats per move in each plan's room
    next_states: np.ndarray

    def q(self, n: int, t: int, s: int) -> np.ndarray:
        """``(9,)`` Q of episode ``n``'s plan at step ``t`` in state ``s``."""
        k = int(self.keys[n][t])
        nxt = self.next_states[s]
        ahead = np.where(nxt >= 0, self.v[t + 1, k, np.maximum(nxt, 0)], -np.inf)
        return np.concatenate([self.r[k, s] + self.move_cost[k] + ahead, [self.r[k, s] + self.e[k, s]]])

    def rollout(self, n: int, start: int) -> np.ndarray:
        s, path = int(start), [int(start)]
        for t in range(len(self.keys[n])):
            a = int(np.argmax(self.q(n, t, s)))
            if a == EXIT:
                break
            s = int(self.next_states[s, a])
            path.append(s)
        return np.asarray(path, dtype=np.int64)

    def nll(self, n: int, d: Demo) -> float:
        acts = [*d.moves.tolist(), EXIT]
        total = 0.0
        for t, (s, a) in enumerate(zip(d.states, acts, strict=True)):
            total -= self.q(n, t, int(s))[a] - self.v[t, int(self.keys[n][t]), int(s)]
        return float(total)


def causal_plans(model: Any, data: Any, chunk: int = 128) -> CausalPlans:
    """:class:`CausalPlans` of every episode of ``data`` (DemoTensors or SightTensors; ``model`` any with
    ``key_maps`` and ``plan_costs``): each episode's distinct plan keys, planned in batches of ``chunk``."""
    keys: list[np.ndarray] = []
    plan_keys: list[np.ndarray] = []
    total = 0
    for n in range(len(data)):
        uniq, inverse = np.unique(data.cue_base[n].numpy(), return_inverse=True)
        keys.append(inverse.reshape(-1) + total)
        plan_keys.append(uniq)
        total += len(uniq)
    all_keys = torch.as_tensor(np.concatenate(plan_keys))
    rs, es, vs, cs = [], [], [], []
    with torch.no_grad():
        for lo in range(0, len(all_keys), chunk):
            base = all_keys[lo : lo + chunk]
            r, e = model.key_maps(data, base)
            tc = model.plan_costs(data, base)
            vs.append(soft_values(r, e, tc, data.horizon).v.flatten(2))
            rs.append(r.flatten(1))
            es.append(e.flatten(1))
            cs.append(tc[:, torch.as_tensor(MOVE_TYPE)])
    return CausalPlans(
        keys=keys,
        r=torch.cat(rs).numpy(),
        e=torch.cat(es).numpy(),
        v=torch.cat(vs, dim=1).numpy(),
        move_cost=torch.cat(cs).numpy(),
        next_states=data.grid.next_states(),
    )


def _figures(grid: Grid, path: np.ndarray, d: Demo, end_xy: np.ndarray | None = None) -> dict[str, Any]:
    centres = grid.centres()
    end = centres[path[-1]] if end_xy is None else end_xy
    human = centres[d.states]
    out: dict[str, Any] = {
        "dtw_to_human_m": dtw(centres[path], human),
        "frechet_to_human_m": frechet(centres[path], human),
    }
    if d.goal_xy is not None:
        out["final_distance_m"] = float(np.linalg.norm(end - d.goal_xy))
    point = d.info.get("strategy_point")  # simulated people: where this person meant to end
    if point is not None:
        out["strategy_distance_m"] = float(np.linalg.norm(end - np.asarray(point, dtype=np.float64)))
    return out


def _success(fig: dict[str, Any], radius: float) -> dict[str, Any]:
    if "final_distance_m" in fig:
        fig["success"] = float(fig["final_distance_m"] <= radius)
    if "strategy_distance_m" in fig:
        fig["strategy_success"] = float(fig["strategy_distance_m"] <= radius)
    return fig


@dataclass(frozen=True)
class Scorers:
    """What scores an episode: the plans of every planner model (``irl``, ``rule_*``) and BC with its
    inputs (``bc_data``: the tensors BC was encoded with, same rows as the plans)."""

    plans: dict[str, CausalPlans]
    bc: BCModel | None
    bc_data: Any
    horizon: int


def _paths(i: int, d: Demo, sc: Scorers, grid: Grid) -> dict[str, np.ndarray]:
    """Every deterministic model's walk from the human's start cell."""
    start = int(d.states[0])
    paths = {name: plans.rollout(i, start) for name, plans in sc.plans.items()}
    if sc.bc is not None:
        paths["bc"] = sc.bc.rollout(sc.bc_data, i, start, grid.next_states())
    return paths


def _likelihoods(i: int, d: Demo, sc: Scorers) -> dict[str, float | None]:
    """NLL of the human's decisions under each model that has one (``None`` outside the horizon)."""
    nll: dict[str, float | None] = dict.fromkeys(MODELS)
    if d.n_moves < sc.horizon:
        for name, plans in sc.plans.items():
            nll[name] = plans.nll(i, d)
        nll["uniform"] = float((d.n_moves + 1) * np.log(N_ACTIONS))
        if sc.bc is not None:
            nll["bc"] = float(sc.bc.episode_nll(sc.bc_data, [d], index=i)[0])
    return nll


def _uniform(i: int, d: Demo, grid: Grid, horizon: int, settings: EvalSettings) -> dict[str, Any]:
    """Means over ``settings.samples`` uniformly random walks (success: the share that succeed)."""
    rngs = [np.random.default_rng([settings.seed, 7, i, j]) for j in range(settings.samples)]
    walks = [_figures(grid, _uniform_walk(grid, int(d.states[0]), horizon, rng), d) for rng in rngs]
    out = {k: float(np.mean([w[k] for w in walks])) for k in walks[0]}
    for distance, success in (("final_distance_m", "success"), ("strategy_distance_m", "strategy_success")):
        if distance in out:
            out[success] = float(np.mean([w[distance] <= settings.success_radius_m for w in walks]))
    return out


def _episode(i: int, d: Demo, sc: Scorers, settings: EvalSettings, fallback: Grid) -> EpisodeResult:
    grid = d.grid or fallback
    res = EpisodeResult(
        episode_id=d.episode_id,
        participant=d.participant,
        block=d.block_name,
        scenario=str(d.info.get("scenario")),
        tier=d.tier,
        scored_nll=d.n_moves < sc.horizon,
        n_actions=d.n_moves + 1,
        n_steps=d.n_steps,
        n_stays=d.n_stays,
    )
    radius = settings.success_radius_m
    res.paths = _paths(i, d, sc, grid)
    nll = _likelihoods(i, d, sc)
    for name, path in res.paths.items():
        res.models[name] = _success(_figures(grid, path, d) | {"nll": nll[name]}, radius)
    res.models["uniform"] = _uniform(i, d, grid, sc.horizon, settings) | {"nll": nll["uniform"]}
    human = _success(_figures(grid, d.states, d, end_xy=d.track_xy[-1]), radius)
    keep = ("success", "final_distance_m", "strategy_success", "strategy_distance_m")
    res.models["humans"] = {k: v for k, v in human.items() if k in keep}
    return res


def evaluate(
    model: RewardModel | Any,
    demos: Sequence[Demo],
    data: Any,
    settings: EvalSettings,
    bc: BCModel | None = None,
    *,
    rules: dict[str, tuple[Any, Any]] | None = None,
    bc_data: Any = None,
) -> list[EpisodeResult]:
    """Per-episode results of every model on ``demos`` (encoded as ``data`` for ``model``; ``rules``:
    ``{name: (RuleModel, SightTensors of the same demos)}``; ``bc_data``: BC's tensors, default ``data``);
    see the module doc. This is the one scorer of any trained model on any list of demonstrations."""
    plans = {"irl": causal_plans(model, data)}
    for name, (rule, rule_data) in (rules or {}).items():
        plans[f"rule_{name}"] = causal_plans(rule, rule_data)
    sc = Scorers(plans=plans, bc=bc, bc_data=data if bc_data is None else bc_data, horizon=data.horizon)
    with torch.no_grad():
        return [_episode(i, d, sc, settings, data.grid) for i, d in enumerate(demos)]
