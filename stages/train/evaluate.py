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
``success_radius_m`` of the true goal. Final distance in metres. Human-likeness: DTW (mean matched
distance) and discrete Frechet distance between the model's cell path and the human's, in metres.
NLL of the human's moves and exit (where a model has a likelihood: ``irl``, ``bc``, ``uniform`` = ln 9
per decision) on the episodes within the horizon: the same episodes and the same decisions for every
model. IRL's likelihood is the causal one: decision ``t`` from the plan with the cue of step ``t`` held.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from stages.common.nav.cue import CueTrack
from stages.common.nav.features import FeatureSpec, cue_state
from stages.common.nav.mdp import EXIT, MOVES, N_ACTIONS, Grid
from stages.common.nav.policy import Policy, causal_rollout, soft_value_iteration, unique_states
from stages.train.bc import BCModel
from stages.train.data import DemoTensors, demo_cue
from stages.train.demos import Demo
from stages.train.model import RewardModel
from stages.train.similarity import dtw, frechet

__all__ = ["MODELS", "EpisodeResult", "EvalSettings", "as_policy", "evaluate", "walk_to_points"]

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
        for name, net in model.nets.items()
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


def _irl_q(
    policy: Policy, grid: Grid, cue: CueTrack, spec: FeatureSpec
) -> tuple[np.ndarray, Callable[[int], np.ndarray], Callable[[int], np.ndarray]]:
    """Keys per step and cached ``Q``, ``V`` of the plan holding each distinct snapped cue."""
    distinct, keys = unique_states(cue_state(grid, cue, spec))
    r, e = policy.rewards(grid, distinct)
    nxt = grid.next_states()
    cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def qv(k: int) -> tuple[np.ndarray, np.ndarray]:
        if k not in cache:
            cache[k] = soft_value_iteration(r[k], e[k], policy.move_cost, nxt, policy.horizon)
        return cache[k]

    return keys, (lambda k: qv(k)[0]), (lambda k: qv(k)[1])


def _irl_nll(
    d: Demo, keys: np.ndarray, q_of: Callable[[int], np.ndarray], v_of: Callable[[int], np.ndarray]
) -> float:
    acts = [*d.moves.tolist(), EXIT]
    return float(
        -sum(
            q_of(int(keys[t]))[t, s, a] - v_of(int(keys[t]))[t, s]
            for t, (s, a) in enumerate(zip(d.states, acts, strict=True))
        )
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
    return out


def _success(fig: dict[str, Any], radius: float) -> dict[str, Any]:
    if "final_distance_m" in fig:
        fig["success"] = float(fig["final_distance_m"] <= radius)
    return fig


def _episode(
    i: int, d: Demo, *, policy: Policy, bc: BCModel | None, data: DemoTensors, settings: EvalSettings
) -> EpisodeResult:
    grid, h, spec = data.grid, settings.horizon, data.spec
    scored = d.n_moves < h
    res = EpisodeResult(
        d.episode_id,
        d.participant,
        d.block_name,
        str(d.info.get("scenario")),
        d.tier,
        scored,
        d.n_moves + 1,
        d.n_steps,
        d.n_stays,
    )
    start, nxt = int(d.states[0]), grid.next_states()
    cue = demo_cue(d, spec, h)
    keys, q_of, v_of = _irl_q(policy, grid, cue, spec)
    paths = {"irl": causal_rollout(q_of, keys, nxt, start)}
    nll: dict[str, float | None] = dict.fromkeys(MODELS)
    if scored:
        nll["irl"] = _irl_nll(d, keys, q_of, v_of)
        nll["uniform"] = float((d.n_moves + 1) * np.log(N_ACTIONS))
    if bc is not None:
        paths["bc"] = bc.rollout(data, i, start, nxt)
        if scored:
            nll["bc"] = float(bc.episode_nll(data, [d], index=i)[0])
    for name, point in _POINT_OF.items():
        paths[name] = walk_to_points(grid, start, cue.point(point))
    if d.goal_xy is not None:
        paths["oracle_goal"] = walk_to_points(grid, start, np.repeat(d.goal_xy[None], h, axis=0))
    for name, path in paths.items():
        res.models[name] = _success(_figures(grid, path, d) | {"nll": nll[name]}, settings.success_radius_m)
    rngs = [np.random.default_rng([settings.seed, 7, i, j]) for j in range(settings.samples)]
    walks = [_figures(grid, _uniform_walk(grid, start, h, rng), d) for rng in rngs]
    res.models["uniform"] = _success(
        {k: float(np.mean([w[k] for w in walks])) for k in walks[0]}, settings.success_radius_m
    )
    if "final_distance_m" in res.models["uniform"]:
        res.models["uniform"]["success"] = float(
            np.mean([w["final_distance_m"] <= settings.success_radius_m for w in walks])
        )
    res.models["uniform"]["nll"] = nll["uniform"]
    human = _success(_figures(grid, d.states, d, end_xy=d.track_xy[-1]), settings.success_radius_m)
    res.models["humans"] = {k: v for k, v in human.items() if k in ("success", "final_distance_m")}
    res.paths = paths
    return res


def evaluate(
    model: RewardModel,
    demos: Sequence[Demo],
    data: DemoTensors,
    settings: EvalSettings,
    bc: BCModel | None = None,
) -> list[EpisodeResult]:
    """Per-episode results of every model on ``demos`` (encoded as ``data``); see the module doc."""
    policy = as_policy(model, data.grid, settings.horizon)
    with torch.no_grad():
        return [
            _episode(i, d, policy=policy, bc=bc, data=data, settings=settings) for i, d in enumerate(demos)
        ]
