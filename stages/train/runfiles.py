"""The run folder's files: ``run.json`` (what the export needs), ``model.npz`` (final weights), checkpoints.

``RUN/run.json`` (``format: miracle.run`` version 3; read by ``stages.export``) holds the feature spec
(``stages.common.nav.reward_features.FeatureSpec``: kind, stimulus mode, cue spec, seconds per step), the grid
and MDP settings, the weights' file name and sha256, and the training data's fingerprint (the dataset
manifest's sha256). Weights are
plain arrays in a deterministic npz (``stages.common.nav.policy.weights_bytes``); nothing is ever unpickled.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from stages.common.io.atomic import atomic_write_bytes, atomic_write_json
from stages.common.io.hashing import sha256_bytes
from stages.common.nav.mdp import ACTION_NAMES, Grid
from stages.common.nav.policy import weights_bytes
from stages.common.nav.reward_features import FeatureSpec

__all__ = ["RUN_FILE", "RUN_FORMAT_VERSION", "WEIGHTS_NAME", "run_spec", "write_run", "write_weights"]

RUN_FILE = "run.json"
RUN_FORMAT_VERSION = 3
WEIGHTS_NAME = "model.npz"


def write_weights(path: Path, arrays: dict[str, np.ndarray]) -> str:
    """Write ``arrays`` atomically as a deterministic npz; return its sha256."""
    data = weights_bytes(arrays)
    atomic_write_bytes(path, data)
    return sha256_bytes(data)


def run_spec(
    grid: Grid,
    *,
    spec: FeatureSpec,
    hidden: tuple[int, ...],
    horizon: int,
    dt: float,
    stay_probability: float,
    weights_sha256: str,
    training: dict[str, Any],
) -> dict[str, Any]:
    """The content of ``run.json``."""
    return {
        "format": "miracle.run",
        "format_version": RUN_FORMAT_VERSION,
        "features": spec.to_dict(),
        "grid": {**grid.spec(), "cells": max(grid.nx, grid.ny), "room_size_xy": list(grid.room_size_xy)},
        "mdp": {
            "actions": list(ACTION_NAMES),
            "horizon": horizon,
            "dt_s": dt,
            "stay_probability": stay_probability,
            "end_state": "exit action into an absorbing zero-reward state",
            "hidden": list(hidden),
        },
        "weights": {"file": WEIGHTS_NAME, "sha256": weights_sha256},
        "training": training,
    }


def write_run(out: Path, spec: dict[str, Any]) -> None:
    atomic_write_json(Path(out) / RUN_FILE, spec)
