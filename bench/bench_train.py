"""Training rows: time per epoch of our batched soft value iteration + backward pass against the
``imitation`` package's tabular MCE IRL (``imitation.algorithms.mce_irl``), same grid, features and demos;
and, in the same run, our causal-cue epoch against our static-reward epoch on the same demos.

Protocol (one run, both sides on the same machine, one thread each):

- Demonstrations: synthetic goal-seeking walkers (``stages.train.synthetic``), 96 for training and 32
  held out, on the 20 x 20 grid of a 10 x 10 m room, horizon 48 moves; features ``full`` (position,
  distance to the wall, and the offset, distance and spread of the cue). For the comparison with
  imitation the cue is static (``stimulus="centre"``, the whole track's circle centre): every episode has
  its own stimulus and so its own feature map and MDP.
- Ours, static: ``stages.train.fit.fit_stage`` with ``objective="schedule"`` (minibatches of 16
  episodes, soft VI as 3 x 3 convolutions, forward visitations, surrogate backward, Adam) - its reward
  model adds the exit reward and move-type costs of our method.
- Ours, causal: the default training (``stimulus="causal"``, ``objective="causal"``: a plan per distinct
  cue of each episode, autograd through the batched value iteration), same demos; the target is an epoch
  at most 3x the static one.
- imitation: per episode, ``mce_partition_fh`` + ``mce_occupancy_measures`` on a tabular MDP of the
  grid plus an absorbing state (8 moves that stay put at a wall, an exit action, reward = MLP(features),
  zero at the absorbing state), then the MCEIRL loss ``(D - D_demo) . r`` and one Adam step per
  minibatch of 16 episodes, exactly as ``MCEIRL._train_step`` does for one MDP. imitation cannot batch
  MDPs, so an epoch is a loop over episodes. It runs in ``.venv-bench`` (imitation pulls in pyarrow,
  which ``.venv`` must never hold), created here on first use, with torch 2.13.0 as in ``.venv``.
- Both train ``EPOCHS`` epochs with Adam lr 1e-3 (our move costs 5e-2) and report the held-out NLL per
  decision (move or exit) of the demonstrations under their own soft policy.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from bench.rows import Row

ROOT = Path(__file__).resolve().parents[1]
BENCH_VENV = ROOT / ".venv-bench"
PEER = Path(__file__).with_name("imitation_mce_peer.py")
EPOCHS, HORIZON, N_TRAIN, N_TEST, BATCH = 10, 48, 96, 32, 16
PEER_SPEC = ("torch==2.13.0", "imitation==1.0.1")


def ensure_bench_venv() -> Path:
    """``.venv-bench/bin/python`` with imitation installed (created on first use)."""
    python = BENCH_VENV / "bin" / "python"
    if not python.exists():
        subprocess.run([sys.executable, "-m", "venv", str(BENCH_VENV)], check=True)
    probe = subprocess.run(
        [str(python), "-c", "import imitation.algorithms.mce_irl"], capture_output=True, check=False
    )
    if probe.returncode != 0:
        subprocess.run([str(python), "-m", "pip", "install", "--quiet", *PEER_SPEC], check=True)
    return python


def _static_features(grid, demos, spec):  # type: ignore[no-untyped-def]
    """``(N, S, F)`` the static reward inputs of each episode (the peer's state features)."""
    from stages.common.nav.reward_features import cell_inputs, cue_inputs, cue_state  # noqa: PLC0415
    from stages.train.data import demo_cue  # noqa: PLC0415

    cells = cell_inputs(grid, spec.inputs("reward_cell"))
    out = []
    for d in demos:
        state = cue_state(grid, demo_cue(d, spec, 1), spec)
        out.append(np.concatenate([cue_inputs(grid, state, spec)[0], cells], axis=-1))
    return np.stack(out)


def _data(path: Path):  # type: ignore[no-untyped-def]
    """Write the shared demos to ``path`` (npz) and return them with the static feature spec."""
    from stages.common.nav.mdp import Grid  # noqa: PLC0415
    from stages.common.nav.reward_features import FeatureSpec  # noqa: PLC0415
    from stages.train.data import seconds_per_step  # noqa: PLC0415
    from stages.train.synthetic import synthetic_demos  # noqa: PLC0415

    grid = Grid((10.0, 10.0), 0.5)
    demos = synthetic_demos(np.random.default_rng(11), N_TRAIN + N_TEST, grid)
    demos = [d for d in demos if d.n_moves < HORIZON][: N_TRAIN + N_TEST]
    train, test = demos[:N_TRAIN], demos[N_TRAIN:]
    width = HORIZON + 1
    states = np.full((len(demos), width), -1, dtype=np.int64)
    actions = np.full((len(demos), width), -1, dtype=np.int64)
    for i, d in enumerate(demos):
        states[i, : len(d.states)] = d.states
        actions[i, : d.n_moves + 1] = [*d.moves.tolist(), 8]
    spec = FeatureSpec(kind="full", stimulus="centre", seconds_per_step=seconds_per_step(train, 0.1))
    np.savez(
        path,
        feats=_static_features(grid, demos, spec),
        next_states=grid.next_states(),
        states=states,
        actions=actions,
        n_train=np.array(len(train)),
        horizon=np.array(HORIZON),
        epochs=np.array(EPOCHS),
        batch=np.array(BATCH),
    )
    return grid, train, test, spec


def _ours(grid, train, test, spec, objective: str, *, lr: float = 1e-3) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """CPU seconds per epoch and held-out NLL per move of our training with ``spec`` and ``objective``."""
    from stages.train.fit import FitSettings, fit_stage, nll_per_move  # noqa: PLC0415
    from stages.train.kinds import encode_for, new_reward  # noqa: PLC0415

    data, test_data = encode_for(train, grid, spec, HORIZON), encode_for(test, grid, spec, HORIZON)
    kw = {
        "lr": lr,
        "cost_lr": 5e-2,
        "horizon": HORIZON,
        "batch_size": BATCH,
        "seed": 0,
        "objective": objective,
    }
    fit_stage(new_reward(spec, (128, 128), 0), data, FitSettings(epochs=1, **kw), stage=99, progress=False)
    model = new_reward(spec, (128, 128), seed=0)
    start = time.process_time()
    fit_stage(model, data, FitSettings(epochs=EPOCHS, **kw), stage=1, progress=False)
    per_epoch = (time.process_time() - start) / EPOCHS
    return per_epoch, nll_per_move(model, test_data, objective)


def run() -> list[Row]:
    out = ROOT / "out" / "bench"
    out.mkdir(parents=True, exist_ok=True)
    data_path = out / "train_bench_demos.npz"
    from dataclasses import replace  # noqa: PLC0415

    grid, train, test, spec = _data(data_path)
    ours_epoch, ours_nll = _ours(grid, train, test, spec, "schedule")
    causal_epoch, causal_nll = _ours(grid, train, test, replace(spec, stimulus="causal"), "causal")
    python = ensure_bench_venv()
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    proc = subprocess.run(
        [str(python), str(PEER), str(data_path)], capture_output=True, text=True, check=True, env=env
    )
    peer = json.loads(proc.stdout.strip().splitlines()[-1])
    note = f"{EPOCHS} epochs, {len(train)} train / {len(test)} held-out demos, 20x20 grid, horizon {HORIZON}"
    return [
        Row(
            "train",
            "time per epoch (CPU s)",
            "s",
            ours_epoch,
            "imitation MCE IRL",
            peer["epoch_s"],
            higher_is_better=False,
            target=20.0,
            note=note,
        ),
        Row(
            "train",
            "held-out NLL per move",
            "nats",
            ours_nll,
            "imitation MCE IRL",
            peer["heldout_nll_per_move"],
            higher_is_better=False,
            target=1.0,
            note="same demos, each under its own soft policy",
        ),
        Row(
            "train",
            "causal-cue epoch vs static-reward epoch (CPU s)",
            "s",
            causal_epoch,
            "ours, static reward",
            ours_epoch,
            higher_is_better=False,
            target=1 / 3,
            note=f"same demos; causal held-out NLL/move {causal_nll:.3f} (the hidden-goal task) vs static "
            f"{ours_nll:.3f} (given the whole track's centre)",
        ),
    ]
