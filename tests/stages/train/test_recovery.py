"""Reward recovery: demonstrations sampled from a known reward; the learned reward's plans end where the
known reward's do, for goals and starts never seen in training."""

from __future__ import annotations

import numpy as np

from stages.common.nav.belief import observe
from stages.common.nav.mdp import MOVES, Grid
from stages.common.nav.policy import rollout, soft_value_iteration
from stages.common.nav.reward_features import FeatureSpec
from stages.train.data import encode
from stages.train.demos import Demo
from stages.train.evaluate import as_policy
from stages.train.fit import FitSettings, fit_stage
from stages.train.model import RewardModel

GRID = Grid((4.0, 4.0), 0.5)  # 8 x 8 cells
SPEC = FeatureSpec(kind="circle", seconds_per_step=0.4)
H = 16


def _true_q(goal: np.ndarray) -> np.ndarray:
    """Known reward: -0.4 per visited cell, exit +3 in the goal's cell and -3 elsewhere."""
    near = GRID.state_of(goal) == np.arange(GRID.n_states)
    r, e = np.full(GRID.n_states, -0.4), np.where(near, 3.0, -3.0)
    return soft_value_iteration(r, e, np.zeros(8), GRID.next_states(), H)[0]


def _demo(i: int, rng: np.random.Generator) -> Demo:
    goal, start = rng.uniform(-1.9, 1.9, 2), int(rng.integers(GRID.n_states))
    states = rollout(_true_q(goal), GRID.next_states(), start, temperature=1.0, rng=rng)
    cells = np.stack(np.divmod(states, GRID.nx)[::-1], axis=-1)
    moves = [MOVES.index(tuple(int(v) for v in step)) for step in np.diff(cells, axis=0)]
    t = np.arange(5) * 0.1
    return Demo(
        episode_id=f"known_{i}",
        participant=f"p-{i % 4}",
        states=states,
        moves=np.array(moves, dtype=np.int64),
        stimulus=observe(t, np.repeat(goal[None], 5, axis=0)),  # a still light on the goal: the cue
        t0=0.0,
        n_steps=len(moves),
        n_stays=0,
        track_xy=GRID.centres()[states],
        goal_xy=goal,
        tier=1,
    )


def test_learned_reward_plans_like_the_known_one() -> None:
    rng = np.random.default_rng(0)
    demos = [_demo(i, rng) for i in range(80)]
    model = RewardModel(SPEC, (32, 32), seed=0)
    settings = FitSettings(epochs=30, lr=5e-3, cost_lr=5e-2, batch_size=16, horizon=H, seed=0)
    fit = fit_stage(model, encode(demos, GRID, SPEC, H), settings, stage=1, progress=False)
    assert fit.losses[-1] < fit.losses[0]
    policy, nxt = as_policy(model, GRID, H), GRID.next_states()
    agree = 0
    for _ in range(30):  # new goals and starts
        goal, start = rng.uniform(-1.9, 1.9, 2), int(rng.integers(GRID.n_states))
        truth = rollout(_true_q(goal), nxt, start)
        learned = policy.causal_rollout(GRID, start, observe(np.zeros(1), goal[None]), 0.0)
        agree += int(learned[-1] == truth[-1])
    assert agree >= 27
