"""Curriculum orders, and training one order stage by stage with a checkpoint after each stage.

``best-first`` (the paper's): tier 1 (the latest trials), then tiers 1-2, then 1-3; ``worst-first``: the
reverse; ``none``: all tiers in one stage. Each stage warm-starts from the previous stage's weights with a
fresh Adam state, so a stage depends only on its start weights and the seed: a run interrupted after stage
``k`` resumes from ``RUN/checkpoints/<order>/stage_<k>.npz`` and gives the same weights as an
uninterrupted run. A checkpoint is used only when its ``fingerprint`` (config, data, fold, order and
epochs) matches. Each stage keeps the weights of its best epoch on the validation participants (inside
the training set of the fold); the record says which epoch that was.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from stages.common.io.atomic import atomic_write_json
from stages.common.io.hashing import sha256_file
from stages.common.nav.mdp import Grid
from stages.common.nav.policy import read_weights
from stages.common.nav.reward_features import FeatureSpec
from stages.train.augment import symmetric_copies
from stages.train.demos import Demo
from stages.train.fit import FitSettings, fit_stage
from stages.train.kinds import encode_for
from stages.train.runfiles import write_weights

__all__ = ["CHECKPOINT_VERSION", "OrderResult", "curriculum_stages", "train_order"]

#: Part of every checkpoint's fingerprint: bump it when a stage record or the training maths change.
CHECKPOINT_VERSION = 4


def curriculum_stages(order: str, tiers: Sequence[int]) -> list[tuple[int, ...]]:
    """The tiers of each stage of ``order`` (tiers numbered 1 = latest)."""
    levels = sorted(set(tiers))
    if order == "none":
        return [tuple(levels)]
    seq = levels if order == "best-first" else levels[::-1]
    return [tuple(sorted(seq[: k + 1])) for k in range(len(seq))]


@dataclass(frozen=True)
class OrderResult:
    """The final model of an order, one record per stage (tiers, episodes, epochs, losses) and the stages
    taken from checkpoints (kept out of the records, so a resumed run writes the same metrics)."""

    model: Any
    stages: list[dict[str, Any]]
    resumed: list[int] = field(default_factory=list)


def _load_checkpoint(folder: Path, k: int, fingerprint: str) -> tuple[dict[str, Any], dict[str, Any]] | None:
    meta_path, weights = folder / f"stage_{k}.json", folder / f"stage_{k}.npz"
    if not (meta_path.is_file() and weights.is_file()):
        return None
    try:
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):  # unreadable, not JSON, nested too deep: retrain
        return None
    if not isinstance(meta, dict) or meta.get("fingerprint") != fingerprint:
        return None
    if meta.get("weights_sha256") != sha256_file(weights):
        return None
    return meta, read_weights(weights)


def train_order(
    order: str,
    demos: Sequence[Demo],
    grid: Grid,
    *,
    spec: FeatureSpec,
    init: Any,
    settings: FitSettings,
    folder: Path,
    fingerprint: str,
    validation: Any | None = None,
    progress: bool = True,
) -> OrderResult:
    """Train ``order`` on ``demos`` from a copy of ``init``; checkpoints go to ``folder``."""
    model = copy.deepcopy(init)
    records, resumed = [], []
    stages = curriculum_stages(order, [d.tier for d in demos if d.tier is not None])
    for k, tiers in enumerate(stages, start=1):
        stage_fp = f"{fingerprint}:{order}:{k}:{settings.epochs}:v{CHECKPOINT_VERSION}"
        found = _load_checkpoint(folder, k, stage_fp)
        if found is not None:
            meta, arrays = found
            model.load_arrays(arrays, str(folder / f"stage_{k}.npz"))
            records.append(meta["record"])
            resumed.append(k)
            continue
        chosen = [d for d in demos if d.tier in tiers]
        copied, copies = symmetric_copies(chosen, grid) if settings.augment else (chosen, 1)
        data = encode_for(copied, grid, spec, settings.horizon)
        desc = f"{order} stage {k}/{len(stages)} tiers {'-'.join(map(str, tiers))}"
        fit = fit_stage(
            model, data, settings, stage=k, validation=validation, desc=desc, progress=progress, copies=copies
        )
        record: dict[str, Any] = {
            "stage": k,
            "tiers": list(tiers),
            "episodes": len(chosen),
            "epochs": settings.epochs,
        }
        record["train_nll_per_move"] = [round(x, 6) for x in fit.losses]
        record["validation_nll_per_move"] = [round(x, 6) for x in fit.validation]
        record["best_epoch"] = fit.best_epoch
        sha = write_weights(folder / f"stage_{k}.npz", model.to_arrays())
        atomic_write_json(
            folder / f"stage_{k}.json", {"fingerprint": stage_fp, "weights_sha256": sha, "record": record}
        )
        records.append(record)
    return OrderResult(model, records, resumed)
