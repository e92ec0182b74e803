"""Wiring of ``miracle study``: populations x CV repeats x folds x models, then ``summary.json`` and a report.

Per population (a simulated strategy, ``miracle simulate --strategy``) under ``OUT/<population>/``:
``raw/`` + ``truth/`` (simulate), ``dataset/`` (ingest with a fresh key of the population's own, in
``secrets/``: the figures hold for any key because the folds do not depend on it), tiers, then two
cross-validated training runs on the same folds: ``irl/`` (the default features) and ``irl_circle/``
(``--features circle``, the ablation), each with ``--repeats`` repeats of ``--folds`` folds (its folds run
on the executor: ``local`` processes or ``ray``). Every step leaves a stamp of its settings in
``OUT/<population>/.stamps/``; a rerun with the same settings skips the steps already done (training
resumes from its checkpoints anyway). Then ``OUT/summary.json`` (schema ``miracle.study_summary``:
``pipeline.study_summary``) and ``OUT/report.html`` with its PNGs (``pipeline.study_report``).

With ``real`` (a DeFINE study folder, e.g. ``../shared/define-sample``) the real participant is ingested
with a fresh key into a temporary folder and scored by every population's trained run (``miracle score``:
``pipeline.score``): reported beside the simulated figures, never used to choose anything.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from tqdm.auto import tqdm

from pipeline.score import score_run
from pipeline.study_config import StudyConfig
from pipeline.study_report import write_report
from pipeline.study_summary import population_summary, summary_record
from schemas import validate
from schemas.errors import ConfigError
from stages.common.io.atomic import atomic_write_json, canonical_json
from stages.ingest import IngestConfig
from stages.ingest import run as run_ingest
from stages.simulate import SimulateConfig
from stages.simulate import run as run_simulate
from stages.tiers import TiersConfig
from stages.tiers import run as run_tiers
from stages.train import TrainConfig
from stages.train import run as run_train
from stages.train.cv import repeats_from_record

__all__ = ["StudyResult", "run_study"]

SUMMARY, REPORT = "summary.json", "report.html"


@dataclass(frozen=True)
class StudyResult:
    summary: Path
    report: Path
    record: dict[str, Any]


class _Steps:
    """Runs a population's steps, each once per settings (a stamp file records the settings it ran with)."""

    def __init__(self, folder: Path) -> None:
        self.stamps = folder / ".stamps"

    def once(self, name: str, settings: dict[str, Any], step: Callable[[], object]) -> None:
        stamp = self.stamps / f"{name}.json"
        text = canonical_json(settings)
        if stamp.is_file() and stamp.read_text(encoding="utf-8") == text:
            return
        step()
        stamp.parent.mkdir(parents=True, exist_ok=True)
        stamp.write_text(text, encoding="utf-8")


def _settings(config: Any) -> dict[str, Any]:
    """A stage config as JSON-able settings (paths as text)."""
    return {k: str(v) if isinstance(v, Path) else v for k, v in dataclasses.asdict(config).items()}


def _train_config(config: StudyConfig, dataset: Path, out: Path, features: str | None) -> TrainConfig:
    # the ablation run (``features`` given) trains IRL only: BC and the rules come from the main run's folds
    extra = {} if features is None else {"features": features, "baselines": False}
    return TrainConfig(
        dataset=dataset,
        out=out,
        repeats=config.repeats,
        folds=config.folds,
        fold_seed=config.seed,
        epochs=config.epochs,
        bc_epochs=config.bc_epochs,
        executor=config.executor,
        workers=config.workers,
        progress=config.progress,
        **extra,  # type: ignore[arg-type]
    )


def _population(config: StudyConfig, name: str) -> dict[str, Any]:
    """Simulate, ingest, tier and train one population; its summary entry."""
    folder = config.out / name
    steps = _Steps(folder)
    raw, truth, dataset = folder / "raw", folder / "truth" / "ground_truth.json", folder / "dataset"
    sim = SimulateConfig(
        out=raw,
        truth_out=truth,
        participants=config.participants,
        seed=config.seed,
        n_training=config.trials,
        n_testing=config.trials,
        progress=config.progress,
        strategy=name,
    )
    steps.once("simulate", _settings(sim), lambda: run_simulate(sim))
    ingest = IngestConfig(
        raw=raw,
        out=dataset,
        key=folder / "secrets" / "pseudonym.key",
        new_key=True,
        truth=truth,
        workers=config.workers,
        progress=config.progress,
    )
    steps.once("ingest", _settings(ingest) | {"after": _settings(sim)}, lambda: run_ingest(ingest))
    tiers = TiersConfig(dataset=dataset, folds=config.folds, workers=config.workers, progress=config.progress)
    steps.once("tiers", _settings(tiers) | {"after": _settings(sim)}, lambda: run_tiers(tiers))
    records = {}
    for run_name, features in (("irl", None), ("irl_circle", "circle")):
        train = _train_config(config, dataset, folder / run_name, features)
        steps.once(run_name, _settings(train) | {"after": _settings(sim)}, partial(run_train, train))
        records[run_name] = json.loads((folder / run_name / "scores.json").read_text(encoding="utf-8"))
    cv = json.loads((folder / "irl" / "metrics.json").read_text(encoding="utf-8"))["cv"]
    named = cv.get("best_rule")
    entry = population_summary(
        repeats_from_record(records["irl"]),
        repeats_from_record(records["irl_circle"]),
        participants=config.participants,
        folds=config.folds,
        strategy=name,
        seed=config.seed,
        rule=None if named is None else f"rule_{named}",
    )
    entry["layouts_unseen"] = bool(cv.get("repeats", {}).get("layouts_unseen", False))
    return entry


def _real(config: StudyConfig, names: list[str]) -> dict[str, Any]:
    """The real participant(s) scored by every population's trained run (ingested with a fresh key)."""
    assert config.real is not None
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory(prefix="miracle-real-") as tmp:
        dataset = Path(tmp) / "dataset"
        run_ingest(
            IngestConfig(raw=config.real, out=dataset, key=Path(tmp) / "key", new_key=True, progress=False)
        )
        run_tiers(TiersConfig(dataset=dataset, folds=2, workers=1, progress=False))
        for name in names:
            record = score_run(config.out / name / "irl", dataset, progress=False)
            atomic_write_json(config.out / "real" / f"scored_by_{name}.json", record)
            out[name] = {k: record[k] for k in ("episodes", "participants", "models")}
    return out


def run_study(config: StudyConfig) -> StudyResult:
    """Every population, then ``summary.json`` and ``report.html`` (module doc)."""
    populations: dict[str, Any] = {}
    bar = tqdm(config.populations, desc="study: populations", unit="pop", disable=not config.progress)
    for name in bar:
        bar.set_postfix_str(name)
        populations[name] = _population(config, name)
    settings = _settings(config) | {"populations": list(config.populations)}
    settings.pop("progress")
    settings.pop("out")
    notes = [
        "figures: mean over CV repeats, 95% bootstrap interval over participants (2000 draws)",
        "folds hold layouts out; their draw depends on the seed and repeat only, never on the pseudonym key",
    ]
    record = summary_record(populations, settings=settings, notes=notes)
    if config.real is not None:
        try:
            record["real"] = _real(config, list(populations))
        except ConfigError as err:  # the simulated figures stand without it; the summary says why
            record["notes"].append(f"real participant not scored: {err}")
    validate("miracle.study_summary", record, str(config.out / SUMMARY))
    atomic_write_json(config.out / SUMMARY, record)
    figures = config.out / "figures"
    shutil.rmtree(figures, ignore_errors=True)
    figures.mkdir(parents=True)
    for name in populations:
        moments = config.out / name / "irl" / "figures" / "reward_moments.png"
        if moments.is_file():
            shutil.copyfile(moments, figures / f"{name}_reward_moments.png")
    report = write_report(config.out, record)
    return StudyResult(config.out / SUMMARY, report, record)
