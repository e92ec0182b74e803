"""Held-out evaluation of every model on the same episodes with the same success function.

Every model walks the held-out episode from the human's start cell, one model step at a time; step ``t``
happens at wall time ``t0 + t * seconds_per_step`` (the stay model) and sees the cue as it was then
(``stages.common.nav.cue``: nothing later, nothing from the goal):

- ``irl``: the learned reward, greedy; each step decides from a plan that holds the cue of that step for
  every later step (``stages.common.nav.policy.Policy.causal_rollout``: exactly what the robot does);
- ``bc``: behaviour cloning on the same inputs, greedy;
- ``chase`` / ``running_mean`` / ``circle_fit``: one cell per step toward the cue's ``latest`` / ``mean`` /
  ``centre`` point (Kasa circle fit of what was seen so far), exit in its cell;
- ``oracle_goal``: the same walk toward the true goal (a reference, given the answer);
- ``uniform``: uniformly random actions (moves into walls excluded), ``samples`` walks;
- ``humans``: the held-out person's own walk.

Success: the end point (the exit cell's centre; for humans their last recorded position) within
``success_radius_m`` of the true goal; ``strategy_success`` (simulated people, whose truth gives where each
meant to end): within the same radius of that strategy point. Final distance in metres. Human-likeness:
DTW (mean matched distance) and discrete Frechet distance between the model's cell path and the
human's, in metres.
NLL of the human's moves and exit (where a model has a likelihood: ``irl``, ``bc``, ``uniform`` = ln 9
per decision) on the episodes within the horizon: the same episodes and the same decisions for every
model. IRL's likelihood is the causal one: decision ``t`` from the plan with the cue of step ``t`` held.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from stages.common.nav.mdp import EXIT, MOVES, N_ACTIONS, Grid
from stages.common.nav.policy import Policy
from stages.train.bc import BCModel
from stages.train.data import DemoTensors, demo_cue
from stages.train.demos import Demo
from stages.train.model import RewardModel
from stages.train.similarity import dtw, frechet
from stages.train.softvi import soft_values

__all__ = [
    "MODELS",
    "CausalPlans",
    "EpisodeResult",
    "EvalSettings",
    "as_policy",
    "causal_plans",
    "evaluate",
    "walk_to_points",
]

#: Every model of the comparison, in report order.
MODELS = ("irl", "bc", "chase", "running_mean", "circle_fit", "oracle_goal", "uniform", "humans")
_POINT_OF = {"chase": "latest", "running_mean": "mean", "circle_fit": "centre"}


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


def as_policy(model: RewardModel, grid: Grid, horizon: int) -> Policy:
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
        "features": model.spec.to_dict(),
        "mdp": {"horizon": horizon},
        "grid": {"cell_size_m": grid.cell_size_m},
    }
    return Policy(meta=meta, networks=networks, move_cost=arrays["move_cost"].astype(np.float64))


def _toward(grid: Grid, s: int, target: np.ndarray) -> int:
    """The action from ``s`` one cell toward ``target`` (metres), or exit in its cell."""
    here, there = grid.cell_xy(grid.centres()[s]), grid.cell_xy(target)
    step = (int(np.sign(there[0] - here[0])), int(np.sign(there[1] - here[1])))
    return EXIT if step == (0, 0) else MOVES.index(step)


def walk_to_points(grid: Grid, start: int, points: np.ndarray) -> np.ndarray:
    """States of a walk that at step ``t`` moves one cell toward ``points[t]`` and exits in its cell
    (a step without a point, i.e. nothing seen yet, heads for the room centre)."""
    nxt, path = grid.next_states(), [int(start)]
    for p in points:
        a = _toward(grid, path[-1], p if np.all(np.isfinite(p)) else np.zeros(2))
        if a == EXIT:
            break
        path.append(int(nxt[path[-1], a]))
    return np.asarray(path, dtype=np.int64)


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
    move_cost: np.ndarray
    next_states: np.ndarray

    def q(self, n: int, t: int, s: int) -> np.ndarray:
        """``(9,)`` Q of episode ``n``'s plan at step ``t`` in state ``s``."""
        k = int(self.keys[n][t])
        nxt = self.next_states[s]
        ahead = np.where(nxt >= 0, self.v[t + 1, k, np.maximum(nxt, 0)], -np.inf)
        return np.concatenate([self.r[k, s] + self.move_cost + ahead, [self.r[k, s] + self.e[k, s]]])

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


def causal_plans(model: RewardModel, data: DemoTensors) -> CausalPlans:
    """:class:`CausalPlans` of every episode of ``data``."""
    idx = torch.arange(len(data))
    with torch.no_grad():
        r, e = model.maps(data, idx)  # (H, N, ny, nx): each step's cue
        keys: list[np.ndarray] = []
        rows: list[tuple[int, int]] = []
        for n in range(len(data)):
            _, first, inverse = np.unique(data.cue_base[n].numpy(), return_index=True, return_inverse=True)
            keys.append(inverse.reshape(-1) + len(rows))
            rows += [(int(t), n) for t in first]
        t_idx, n_idx = (torch.as_tensor(x) for x in zip(*rows, strict=True))
        rk, ek = r[t_idx, n_idx], e[t_idx, n_idx]
        v = soft_values(rk, ek, model.type_cost, data.horizon).v
    s = data.grid.n_states
    return CausalPlans(
        keys=keys,
        r=rk.reshape(-1, s).numpy(),
        e=ek.reshape(-1, s).numpy(),
        v=v.reshape(data.horizon + 1, -1, s).numpy(),
        move_cost=model.move_cost().detach().numpy(),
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


def _paths(
    i: int, d: Demo, *, plans: CausalPlans, bc: BCModel | None, data: DemoTensors
) -> dict[str, np.ndarray]:
    """Every deterministic model's walk from the human's start cell."""
    grid, h, start = data.grid, data.horizon, int(d.states[0])
    cue = demo_cue(d, data.spec, h)
    paths = {"irl": plans.rollout(i, start)}
    if bc is not None:
        paths["bc"] = bc.rollout(data, i, start, grid.next_states())
    for name, point in _POINT_OF.items():
        paths[name] = walk_to_points(grid, start, cue.point(point))
    if d.goal_xy is not None:
        paths["oracle_goal"] = walk_to_points(grid, start, np.repeat(d.goal_xy[None], h, axis=0))
    return paths


def _likelihoods(
    i: int, d: Demo, *, plans: CausalPlans, bc: BCModel | None, data: DemoTensors
) -> dict[str, float | None]:
    """NLL of the human's decisions under each model that has one (``None`` outside the horizon)."""
    nll: dict[str, float | None] = dict.fromkeys(MODELS)
    if d.n_moves < data.horizon:
        nll["irl"] = plans.nll(i, d)
        nll["uniform"] = float((d.n_moves + 1) * np.log(N_ACTIONS))
        if bc is not None:
            nll["bc"] = float(bc.episode_nll(data, [d], index=i)[0])
    return nll


def _uniform(i: int, d: Demo, data: DemoTensors, settings: EvalSettings) -> dict[str, Any]:
    """Means over ``settings.samples`` uniformly random walks (success: the share that succeed)."""
    rngs = [np.random.default_rng([settings.seed, 7, i, j]) for j in range(settings.samples)]
    walks = [
        _figures(data.grid, _uniform_walk(data.grid, int(d.states[0]), data.horizon, rng), d) for rng in rngs
    ]
    out = {k: float(np.mean([w[k] for w in walks])) for k in walks[0]}
    for distance, success in (("final_distance_m", "success"), ("strategy_distance_m", "strategy_success")):
        if distance in out:
            out[success] = float(np.mean([w[distance] <= settings.success_radius_m for w in walks]))
    return out


def _episode(
    i: int, d: Demo, *, plans: CausalPlans, bc: BCModel | None, data: DemoTensors, settings: EvalSettings
) -> EpisodeResult:
    res = EpisodeResult(
        episode_id=d.episode_id,
        participant=d.participant,
        block=d.block_name,
        scenario=str(d.info.get("scenario")),
        tier=d.tier,
        scored_nll=d.n_moves < data.horizon,
        n_actions=d.n_moves + 1,
        n_steps=d.n_steps,
        n_stays=d.n_stays,
    )
    radius = settings.success_radius_m
    res.paths = _paths(i, d, plans=plans, bc=bc, data=data)
    nll = _likelihoods(i, d, plans=plans, bc=bc, data=data)
    for name, path in res.paths.items():
        res.models[name] = _success(_figures(data.grid, path, d) | {"nll": nll[name]}, radius)
    res.models["uniform"] = _uniform(i, d, data, settings) | {"nll": nll["uniform"]}
    human = _success(_figures(data.grid, d.states, d, end_xy=d.track_xy[-1]), radius)
    keep = ("success", "final_distance_m", "strategy_success", "strategy_distance_m")
    res.models["humans"] = {k: v for k, v in human.items() if k in keep}
    return res


def evaluate(
    model: RewardModel,
    demos: Sequence[Demo],
    data: DemoTensors,
    settings: EvalSettings,
    bc: BCModel | None = None,
) -> list[EpisodeResult]:
    """Per-episode results of every model on ``demos`` (encoded as ``data``); see the module doc."""
    plans = causal_plans(model, data)
    with torch.no_grad():
        return [_episode(i, d, plans=plans, bc=bc, data=data, settings=settings) for i, d in enumerate(demos)]
