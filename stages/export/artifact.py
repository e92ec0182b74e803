"""Build the policy artifact from a training run (layout and format: ``stages.common.nav.policy``).

The run folder holds ``run.json`` (``format: miracle.run``, written by ``stages.train``), the final
weights ``model.npz`` whose sha256 ``run.json`` records, and ``metrics.json``. The artifact copies the
networks and move costs into ``reward.npz`` (deterministic npz, no pickle), and ``policy.json`` says
everything a planner needs without the training code: features, grid, actions, planner settings, the
training data's fingerprint, the held-out metrics and the sha256 of every file. ``policy.json`` is
written last, so a folder with one is complete.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from schemas import validate
from stages.common.io.atomic import atomic_write_bytes, atomic_write_json
from stages.common.io.hashing import sha256_bytes, sha256_file
from stages.common.nav.mdp import ACTION_NAMES, MOVES
from stages.common.nav.policy import (
    POLICY_FILE,
    POLICY_FORMAT_VERSION,
    WEIGHTS_FILE,
    read_weights,
    weights_bytes,
)
from stages.export.errors import RunError

__all__ = ["export_policy", "policy_spec"]

RUN_FILE, METRICS_FILE = "run.json", "metrics.json"
#: The ``miracle.run`` version this export reads (``stages.train.runfiles.RUN_FORMAT_VERSION``).
RUN_FORMAT_VERSION = 3
_KEEP = ("reward/", "reward_cell/", "exit/", "phi/", "tau/", "rho/", "wall/", "move_cost")


def _read_json(path: Path, what: str) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as err:
        raise RunError(f"{path}: missing {what}; is {path.parent} a finished `miracle train` run?") from err
    except (OSError, ValueError, RecursionError) as err:  # RecursionError: JSON nested too deep
        raise RunError(f"{path}: unreadable {what} ({err}); re-run `miracle train`") from err
    if not isinstance(data, dict):
        raise RunError(f"{path}: {what} is not a JSON object; re-run `miracle train`")
    return data


def _read_run(run_dir: Path) -> tuple[dict[str, Any], dict[str, np.ndarray], dict[str, Any]]:
    spec = _read_json(run_dir / RUN_FILE, "run description")
    if spec.get("format") != "miracle.run" or spec.get("format_version") != RUN_FORMAT_VERSION:
        msg = f"{run_dir / RUN_FILE}: not a miracle.run version {RUN_FORMAT_VERSION} file"
        msg += "; re-run `miracle train`"
        raise RunError(msg)
    weights = run_dir / spec["weights"]["file"]
    if not weights.is_file() or sha256_file(weights) != spec["weights"]["sha256"]:
        raise RunError(f"{weights}: missing or not the weights {RUN_FILE} records; re-run `miracle train`")
    metrics = _read_json(run_dir / METRICS_FILE, "metrics")
    return spec, read_weights(weights), metrics


def policy_spec(run: dict[str, Any], metrics: dict[str, Any], files: dict[str, str]) -> dict[str, Any]:
    """The content of ``policy.json`` for a run description, its metrics and the artifact's files."""
    mdp = run["mdp"]
    return {
        "format_version": POLICY_FORMAT_VERSION,
        "kind": "miracle.policy",
        "features": run["features"],
        "grid": {
            "cells": run["grid"]["cells"],
            "trained_room_size_xy": run["grid"]["room_size_xy"],
        },
        "mdp": {
            "horizon": mdp["horizon"],
            "end_state": mdp["end_state"],
            "dt_s": mdp["dt_s"],
            "stay_probability": mdp["stay_probability"],
        },
        "actions": [
            {"name": name, "dx": dx, "dy": dy}
            for name, (dx, dy) in zip(ACTION_NAMES, [*MOVES, (0, 0)], strict=True)
        ],
        "network": {"hidden": mdp["hidden"], "activation": "relu", "output": "linear"},
        "planner": {
            "algorithm": "finite-horizon soft value iteration in log space",
            "temperature": 0.0,
            "horizon": mdp["horizon"],
            "waypoints": "cell centres, room frame, metres, from the start cell to the exit cell",
            "decide": (
                "Policy.decide(room, xy, sightings, now, blocked=None) -> Decision(stop, p_exit, waypoints, "
                "next_xy): from the in-view sightings up to now, held for every step of the plan; stop where "
                "the policy's most likely action is the exit; call again as more is seen"
            ),
            "move_costs": "move_cost (8,) in reward.npz: nats per metre of each move",
        },
        "training": run["training"],
        "metrics": {
            "heldout": metrics.get("heldout", {}),
            "cv": metrics.get("cv", {}),
            "units": metrics.get("units", {}),
        },
        "files": files,
    }


def export_policy(run_dir: Path, out_dir: Path) -> Path:
    """Write the artifact of ``run_dir`` into ``out_dir``; return the path of its ``policy.json``."""
    run_dir, out_dir = Path(run_dir), Path(out_dir)
    run, weights, metrics = _read_run(run_dir)
    kept = {k: v for k, v in weights.items() if k.startswith(_KEEP)}
    data = weights_bytes(kept)
    atomic_write_bytes(out_dir / WEIGHTS_FILE, data)
    spec = policy_spec(run, metrics, {WEIGHTS_FILE: sha256_bytes(data)})
    validate("miracle.policy", spec, str(out_dir / POLICY_FILE))
    atomic_write_json(out_dir / POLICY_FILE, spec)
    return out_dir / POLICY_FILE
