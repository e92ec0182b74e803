"""``miracle score RUN DATASET --out FILE``: score a trained run's models on another dataset."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from pathlib import Path

from pipeline.options import add_config_options, build_config

__all__ = ["ScoreConfig", "register"]


@dataclass(frozen=True)
class ScoreConfig:
    """What ``miracle score`` does (``pipeline.score``)."""

    run: Path = field(metadata={"help": "training run folder (`miracle train`)", "positional": True})
    dataset: Path = field(metadata={"help": "dataset folder (`miracle ingest`)", "positional": True})
    out: Path = field(metadata={"help": "JSON file to write (schema miracle.score)", "metavar": "FILE"})
    workers: int = field(default=1, metadata={"help": "processes reading episodes"})
    progress: bool = field(default=True, metadata={"help": "no progress bar"})


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser(
        "score",
        help="score a trained run's models (IRL, BC, fitted rules, uniform) on another dataset",
        description=(
            "Score RUN's models on every episode of DATASET: NLL per move, final distance, success and DTW "
            "to the human per model (mean and 95%% interval over DATASET's participants), the number of "
            "episodes and participants, and every episode's figures. Writes FILE (schema miracle.score). "
            "Nothing is fitted or chosen on DATASET."
        ),
    )
    add_config_options(parser, ScoreConfig)
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from pipeline.score import score_run  # noqa: PLC0415 - the training stage (torch) loads only here
    from stages.common.io.atomic import atomic_write_json  # noqa: PLC0415

    config = build_config(ScoreConfig, args)
    record = score_run(config.run, config.dataset, workers=config.workers, progress=config.progress)
    atomic_write_json(config.out, record)
    print(f"score: {record['episodes']} episodes of {record['participants']} participants")
    for model, figs in record["models"].items():
        cells = [f"{k} {v['mean']:.3f}" for k, v in figs.items() if v.get("mean") is not None]
        print(f"score: {model:<18} " + ", ".join(cells))
    print(f"score: {config.out}")
    return 0
