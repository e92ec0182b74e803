"""A trained run's models scored on another dataset (contract D; ``miracle score`` wires it).

The run's final model (``run.json`` + ``model.npz``: what ``miracle export`` reads) is loaded as trained,
its fitted rules (``rules.json``: each rule's scalars, fitted with the final model on the same participants)
and its behaviour cloning (``bc.npz``, trained with the final model on the same participants; runs from
before it was kept have none). Every episode of the dataset is encoded on the run's grid size, features and
view, and scored by :func:`stages.train.evaluate.evaluate`, the scorer of the held-out folds: the same
figures and the run's success radius. Nothing is fitted on the dataset.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import torch

from stages.common.nav.reward_features import FeatureSpec
from stages.train.bc import load_bc
from stages.train.errors import DemoError
from stages.train.evaluate import EpisodeResult, EvalSettings, evaluate
from stages.train.kinds import encode_for, encode_rules, new_reward
from stages.train.loading import load_demos
from stages.train.rules import RuleModel

__all__ = ["score_dataset"]


def _arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}


def _read(path: Path) -> dict[str, Any]:
    try:
        data: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as err:
        raise DemoError(f"{path}: not readable ({type(err).__name__}); give a `miracle train` run") from err
    return data


def _rules(run: Path) -> dict[str, RuleModel]:
    path = run / "rules.json"
    if not path.is_file():
        return {}
    out = {}
    for name, scalars in _read(path)["rules"].items():
        model = RuleModel(name)
        model.load_arrays({k: np.asarray(v, dtype=np.float32) for k, v in scalars.items()}, str(path))
        out[name] = model
    return out


def score_dataset(
    run: Path, dataset: Path, *, workers: int = 1, progress: bool = True
) -> tuple[list[EpisodeResult], float]:
    """Per-episode results of ``run``'s models on every usable episode of ``dataset``, and the run's stay
    probability (for NLL per step)."""
    torch.set_num_threads(1)
    meta = _read(run / "run.json")
    metrics = _read(run / "metrics.json") if (run / "metrics.json").is_file() else {}
    spec = FeatureSpec.from_dict(meta["features"])
    horizon, dt = int(meta["mdp"]["horizon"]), float(meta["mdp"]["dt_s"])
    model = new_reward(spec, tuple(int(h) for h in meta["mdp"]["hidden"]), 0)
    model.load_arrays(_arrays(run / meta["weights"]["file"]), str(run / meta["weights"]["file"]))
    demos, grid, _ = load_demos(
        dataset,
        cells=int(meta["grid"]["cells"]),
        dt=dt,
        view=spec.sightings.view,
        workers=workers,
        progress=progress,
    )
    if not demos:
        raise DemoError(f"{dataset}: no episode with a fly to observe; nothing to score")
    settings = EvalSettings(
        horizon=horizon,
        success_radius_m=float(metrics.get("settings", {}).get("success_radius_m", 0.5)),
        seed=0,
        samples=4,
    )
    rules = _rules(run)
    rule_data = encode_rules(demos, grid, spec, horizon) if rules else None
    data = encode_for(demos, grid, spec, horizon)
    hidden = tuple(int(h) for h in meta["mdp"]["hidden"])
    bc_path = run / "bc.npz"
    bc = load_bc(_arrays(bc_path), data, hidden, str(bc_path)) if bc_path.is_file() else None
    with torch.no_grad():
        results = evaluate(
            model, demos, data, settings, bc, rules={name: (m, rule_data) for name, m in rules.items()}
        )
    return results, float(meta["mdp"]["stay_probability"])
