"""Held-out evaluation of a reward model (and the baselines) on participants never trained on.

Units. *Per move*: each demonstrated cell change and the final exit is one decision; uniform is
``ln 9``. *Per step* (0.1 s, the paper's): each resampled step is a stay or a move, with the stay
probability ``p`` fitted on the training set, so a demo's per-step NLL is
``[n_stay (-ln p) + (n_moves + 1) (-ln(1 - p)) + NLL_moves] / (n_steps + 1)``, uniform ``ln 9`` (8 moves
+ stay). BC shares the stay model, so the two differ only in how they pick moves.

Success: the rollout's exit cell within one cell (Chebyshev) of the true goal's cell. EVD under the true
reward ``R* = 1[exit within one cell of the goal] - 0.01 per move``: ``V*`` (the shortest way there) minus
the value of the learned soft policy (temperature 1), computed exactly by the forward pass.

The paper's objective, for the record: ``MEL`` = mean entropy of the learned policy at the held-out
humans' (time, state) pairs, ``AL = sum_s f(s) H(pi_0(.|s))`` with ``f`` their state frequency;
``MEO = MEL + AL``. Both are entropies of the policy alone: they never look at which move the human made,
so they measure how undecided the policy is, not how well it fits (a policy that always exits scores 0).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from stages.common.nav.policy import rollout, soft_value_iteration
from stages.train.bc import BCModel
from stages.train.data import DemoTensors
from stages.train.demos import Demo
from stages.train.fit import reward_maps
from stages.train.model import RewardModel
from stages.train.similarity import ade, dtw, frechet, path_length
from stages.train.softvi import forward_visitations, soft_values

__all__ = ["EpisodePlans", "EvalSettings", "evaluate"]

MOVE_PENALTY = 0.01


@dataclass(frozen=True)
class EvalSettings:
    horizon: int
    stay_probability: float
    seed: int = 0
    temperatures: tuple[float, ...] = (0.25, 1.0)
    samples: int = 4


@dataclass
class EpisodePlans:
    """What the figures need per held-out episode."""

    reward: list[np.ndarray] = field(default_factory=list)
    greedy: list[np.ndarray] = field(default_factory=list)


def _mean(values: Sequence[float]) -> float | None:
    vals = [v for v in values if v is not None and np.isfinite(v)]
    return float(np.mean(vals)) if vals else None


def _per_step(demos: Sequence[Demo], nll_moves: np.ndarray, p: float, ok: np.ndarray) -> float | None:
    num = den = 0.0
    for d, nll, good in zip(demos, nll_moves, ok, strict=True):
        if good:
            num += d.n_stays * -np.log(p) + (d.n_moves + 1) * -np.log1p(-p) + nll
            den += d.n_steps + 1
    return num / den if den else None


def _per_move(demos: Sequence[Demo], nll_moves: np.ndarray, ok: np.ndarray) -> float | None:
    den = sum(d.n_moves + 1 for d, good in zip(demos, ok, strict=True) if good)
    return float(nll_moves[ok].sum() / den) if den else None


def _entropy(logits: np.ndarray) -> np.ndarray:
    z = logits - logits.max(axis=-1, keepdims=True)
    p = np.exp(z) / np.exp(z).sum(axis=-1, keepdims=True)
    return -(p * np.where(p > 0, np.log(np.where(p > 0, p, 1.0)), 0.0)).sum(axis=-1)


def _irl_episode(q: np.ndarray, v: np.ndarray, d: Demo) -> tuple[float, list[float]]:
    """NLL of the demo's moves + exit and the policy entropy at each of its steps."""
    acts = [*d.moves.tolist(), 8]
    nll = -sum(q[t, s, a] - v[t, s] for t, (s, a) in enumerate(zip(d.states, acts, strict=True)))
    return float(nll), [float(_entropy(q[t, s])) for t, s in enumerate(d.states)]


def _success(grid: Any, state: int, goal: np.ndarray | None) -> float | None:
    return None if goal is None else float(grid.chebyshev(state, grid.state_of(goal)) <= 1)


def _episode(
    i: int, *, d: Demo, model: RewardModel, data: DemoTensors, settings: EvalSettings, bc: BCModel | None
) -> tuple[dict[str, Any], np.ndarray, np.ndarray]:
    """All per-episode figures, the reward map ``r + e`` and the greedy path (cell centres)."""
    grid, h = data.grid, settings.horizon
    nxt, centres = grid.next_states(), grid.centres()
    r_t, e_t = reward_maps(model, data, torch.tensor([i]))
    r, e = r_t.numpy().ravel(), e_t.numpy().ravel()
    q, v = soft_value_iteration(r, e, model.move_cost().detach().numpy(), nxt, h)
    start, goal = int(d.states[0]), d.goal_xy
    out: dict[str, Any] = {"scored": d.n_moves < h}
    if out["scored"]:
        out["nll_irl"], out["entropy"] = _irl_episode(q, v, d)
        states, counts = np.unique(d.states, return_counts=True)
        out["al"] = ((counts * _entropy(q[0, states])).sum(), counts.sum())
    path = rollout(q, nxt, start)
    out["irl"], out["human"] = _success(grid, int(path[-1]), goal), _success(grid, int(d.states[-1]), goal)
    for k, temp in enumerate(settings.temperatures):
        rngs = [np.random.default_rng([settings.seed, i, k, j]) for j in range(settings.samples)]
        ends = [int(rollout(q, nxt, start, temp, rng)[-1]) for rng in rngs]
        out[f"T={temp:g}"] = _mean([_success(grid, s, goal) for s in ends])  # type: ignore[misc]
    mine, human = centres[path], centres[d.states]
    out |= {"dtw": dtw(mine, human), "frechet": frechet(mine, human), "ade": ade(mine, human)}
    if goal is not None:
        straight = float(np.linalg.norm(centres[start] - goal))
        if straight > grid.cell_size_m:
            out["len_irl"] = path_length(mine) / straight
            out["len_human"] = path_length(d.track_xy) / straight
        best = 1.0 - MOVE_PENALTY * max(int(grid.chebyshev(start, grid.state_of(goal))) - 1, 0)
        out["evd"] = best - _soft_value(r_t, e_t, model, h, start=start, near=_near(grid, goal))
        out["evd_greedy"] = best - (out["irl"] - MOVE_PENALTY * (len(path) - 1))
    if bc is not None:
        feats = data.feats_r[i]
        if out["scored"]:
            st = torch.as_tensor(d.states)
            lp = bc.log_probs(feats[st], st).numpy()
            out["nll_bc"] = float(-lp[np.arange(d.n_moves + 1), [*d.moves.tolist(), 8]].sum())
        out["bc"] = _success(grid, int(bc.rollout(feats, start, nxt, h)[-1]), goal)
    return out, (r + e).reshape(grid.ny, grid.nx), mine


def _by_scenario(demos: Sequence[Demo], rows: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Greedy success of IRL, BC and the humans per DeFINE scenario (fixed goals vs goals drawn at random)."""
    out: dict[str, dict[str, Any]] = {}
    for name in sorted({str(d.info.get("scenario")) for d in demos}):
        sel = [r for d, r in zip(demos, rows, strict=True) if str(d.info.get("scenario")) == name]
        entry: dict[str, Any] = {"episodes": len(sel)}
        for key, col in (("irl", "irl"), ("bc", "bc"), ("humans", "human")):
            entry[key] = _mean([r[col] for r in sel if col in r])
        out[name] = entry
    return out


def _near(grid: Any, goal: np.ndarray) -> np.ndarray:
    return (grid.chebyshev(np.arange(grid.n_states), grid.state_of(goal)) <= 1).reshape(grid.ny, grid.nx)


def _soft_value(
    r: torch.Tensor, e: torch.Tensor, model: RewardModel, h: int, *, start: int, near: np.ndarray
) -> float:
    """Exact value of the soft policy under ``R*``: P(exit near the goal) - penalty x E[moves]."""
    sv = soft_values(r, e, model.type_cost.detach(), h)
    vis = forward_visitations(sv, e, torch.tensor([start]))
    return float((vis.exits[0].numpy() * near).sum()) - MOVE_PENALTY * float(vis.moves.sum())


def evaluate(
    model: RewardModel,
    demos: Sequence[Demo],
    data: DemoTensors,
    settings: EvalSettings,
    bc: BCModel | None = None,
) -> tuple[dict[str, Any], EpisodePlans]:
    """Held-out figures of ``model`` (and ``bc``) on ``demos`` (encoded as ``data``); see the module doc."""
    plans = EpisodePlans()
    rows = []
    with torch.no_grad():
        for i, d in enumerate(demos):
            row, rmap, path = _episode(i, d=d, model=model, data=data, settings=settings, bc=bc)
            rows.append(row)
            plans.reward.append(rmap)
            plans.greedy.append(path)
    ok = np.array([r["scored"] for r in rows])
    nll_irl = np.array([r.get("nll_irl", 0.0) for r in rows])
    nll_bc = np.array([r.get("nll_bc", 0.0) for r in rows])
    col = lambda k: [r[k] for r in rows if k in r]  # noqa: E731
    entropy = [x for r in rows for x in r.get("entropy", [])]
    al_num, al_den = (sum(a) for a in zip(*col("al"), strict=True)) if col("al") else (0.0, 0)
    mel, al = _mean(entropy), (float(al_num / al_den) if al_den else None)
    p = settings.stay_probability
    heldout: dict[str, Any] = {
        "episodes": len(demos),
        "episodes_scored_nll": int(ok.sum()),
        "nll_per_step": {
            "irl": _per_step(demos, nll_irl, p, ok),
            "bc": _per_step(demos, nll_bc, p, ok) if bc is not None else None,
            "uniform": float(np.log(9)),
        },
        "nll_per_move": {
            "irl": _per_move(demos, nll_irl, ok),
            "bc": _per_move(demos, nll_bc, ok) if bc is not None else None,
            "uniform": float(np.log(9)),
        },
        "success_rate": {"irl": _mean(col("irl")), "bc": _mean(col("bc")), "humans": _mean(col("human"))},
        "success_rate_by_scenario": _by_scenario(demos, rows),
        "success_rate_sampled": {f"T={t:g}": _mean(col(f"T={t:g}")) for t in settings.temperatures},
        "evd": {"irl": _mean(col("evd")), "irl_greedy": _mean(col("evd_greedy"))},
        "path_length_ratio": {"irl": _mean(col("len_irl")), "humans": _mean(col("len_human"))},
        "similarity_to_human_m": {k: _mean(col(k)) for k in ("dtw", "frechet", "ade")},
        "paper_objective": {"mel": mel, "al": al, "meo": None if mel is None or al is None else mel + al},
    }
    return heldout, plans
