"""Build a small, really trained policy artifact in seconds, for tests of the policy's consumers.

    from tests.stages.common.nav.policy_fixtures import make_policy
    policy_dir = make_policy(tmp_path)            # POLICY folder (policy.json + reward.npz)
    policy = Policy.load(policy_dir)

Training: 40 synthetic goal-seeking walkers (``stages.train.synthetic``) in a 10 x 10 m room, the default
features (``sightings``; ``features="circle"`` for the circle-fit cue), ``epochs`` epochs of maximum causal
entropy IRL; the run goes to ``tmp_path/run``
and is exported with ``stages.export.artifact.export_policy`` exactly as ``miracle export`` does. Greedy
plans of the result reach the stimulus in most held-out cases after ~30 epochs (``test_policy.py``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from stages.common.io.atomic import atomic_write_json
from stages.common.nav.mdp import Grid
from stages.common.nav.reward_features import FeatureSpec
from stages.export.artifact import export_policy
from stages.train.data import seconds_per_step, stay_probability
from stages.train.fit import FitSettings, fit_stage, nll_per_move
from stages.train.kinds import encode_for, new_reward
from stages.train.runfiles import WEIGHTS_NAME, run_spec, write_run, write_weights
from stages.train.synthetic import synthetic_demos

__all__ = ["make_policy", "make_run"]

HORIZON = 48


def make_run(
    tmp_path: Path, *, epochs: int = 30, seed: int = 0, n_episodes: int = 40, features: str = "sightings"
) -> Path:
    """A training run folder (run.json, model.npz, metrics.json) trained on synthetic walkers."""
    torch.manual_seed(seed)  # only for the test process; the stage itself passes generators
    grid = Grid((10.0, 10.0), 0.5)
    demos = synthetic_demos(np.random.default_rng(seed), n_episodes, grid)
    train, held = demos[: n_episodes * 3 // 4], demos[n_episodes * 3 // 4 :]
    spec = FeatureSpec(kind=features, seconds_per_step=seconds_per_step(train, 0.1))
    data, held_data = encode_for(train, grid, spec, HORIZON), encode_for(held, grid, spec, HORIZON)
    model = new_reward(spec, (128, 128), seed)
    settings = FitSettings(epochs=epochs, lr=3e-3, cost_lr=5e-2, horizon=HORIZON, seed=seed, batch_size=16)
    losses = fit_stage(model, data, settings, stage=1, progress=False).losses
    run = tmp_path / "run"
    sha = write_weights(run / WEIGHTS_NAME, model.to_arrays())
    training = {"dataset_manifest_sha256": None, "source": "synthetic walkers (tests)", "epochs": epochs}
    write_run(
        run,
        run_spec(
            grid,
            spec=spec,
            hidden=(128, 128),
            horizon=HORIZON,
            dt=0.1,
            stay_probability=stay_probability(train),
            weights_sha256=sha,
            training=training,
        ),
    )
    nll = nll_per_move(model, held_data)
    metrics = {"heldout": {"nll_per_move": {"irl": nll, "uniform": float(np.log(9))}}, "train_loss": losses}
    atomic_write_json(run / "metrics.json", metrics)
    return run


def make_policy(tmp_path: Path, *, epochs: int = 30, seed: int = 0, features: str = "sightings") -> Path:
    """A policy artifact folder ``tmp_path/policy`` exported from :func:`make_run`."""
    run = make_run(tmp_path, epochs=epochs, seed=seed, features=features)
    export_policy(run, tmp_path / "policy")
    return tmp_path / "policy"
