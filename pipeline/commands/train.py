"""``miracle train DATASET --out RUN``: deep maximum causal entropy IRL, cross-validated over participants."""

from __future__ import annotations

import argparse

from pipeline.options import add_config_options, build_config

__all__ = ["HELP", "register"]

HELP = "deep MaxEnt IRL from the causal cue, cross-validated over participants, with baselines"


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from stages.train.config import TrainConfig  # noqa: PLC0415 - built only when chosen

    parser = sub.add_parser(
        "train",
        help=HELP,
        description=(
            "Train the reward network by maximum causal entropy IRL on the tiered dataset (run `miracle "
            "tiers` first) in K folds over participants (every participant held out once; epochs chosen on "
            "validation participants inside each fold), beside behaviour cloning and hand-made baselines on "
            "the same episodes. Writes RUN/run.json, model.npz, metrics.json, figures/ and report.html."
        ),
    )
    add_config_options(parser, TrainConfig)
    parser.set_defaults(func=_run)


def _fig(cv: dict, model: str, metric: str) -> str:
    f = cv["models"].get(model, {}).get(metric)
    return "-" if not f or f["mean"] is None else f"{f['mean']:.3f} [{f['ci95'][0]:.3f}, {f['ci95'][1]:.3f}]"


def _run(args: argparse.Namespace) -> int:
    from pipeline.runrecord import record_run  # noqa: PLC0415 - loaded to run
    from stages.train import TrainConfig, run  # noqa: PLC0415 - the stage loads when the command runs

    config = build_config(TrainConfig, args)
    with record_run("train", config, config.out):
        result = run(config)
    cv = result.metrics["cv"]
    print(
        f"train: {cv['folds']} folds, {cv['participants']} participants, {cv['episodes']} held-out episodes"
    )
    for model in cv["models"]:
        print(
            f"train: {model:<13} success {_fig(cv, model, 'success')}"
            f"  NLL/move {_fig(cv, model, 'nll_per_move')}  DTW {_fig(cv, model, 'dtw_to_human_m')}"
        )
    print(f"train: run in {result.out} (report.html)")
    return 0
