"""``miracle simulate``: write the embedded default data (a simulated DeFINE study) and its ground truth."""

from __future__ import annotations

import argparse

from pipeline.options import add_config_options, build_config

__all__ = ["HELP", "register"]

HELP = "write a simulated DeFINE study (the default data) and its ground truth"


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from stages.simulate.config import SimulateConfig  # noqa: PLC0415 - built only when chosen

    parser = sub.add_parser(
        "simulate",
        help=HELP,
        description=(
            "Simulated participants search for the hidden goal with the fly's help and improve over their "
            "trials. Sessions are written in exactly DeFINE's on-disk format under OUT "
            "(<scenario>_<locomotion>/<ppid>/S001/); the true goal of every trial goes to --truth-out only."
        ),
    )
    add_config_options(parser, SimulateConfig)
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from stages.simulate import SimulateConfig, run  # noqa: PLC0415 - the stage loads when the command runs

    config = build_config(SimulateConfig, args)
    result = run(config)
    print(
        f"simulate: {result.sessions} sessions, {result.trials} trials, {result.rows} movement rows in "
        f"{', '.join(result.experiments)} under {result.out}; ground truth in {result.truth_out}"
    )
    print("trials    n  path_length_m  distance_m   score  duration_s")
    for third in result.thirds:
        print(
            f"{third.first_trial:>2}-{third.last_trial:<3} {third.trials:>4} {third.path_length_m:>14.2f} "
            f"{third.distance_m:>11.2f} {third.score:>7.1f} {third.duration_s:>11.2f}"
        )
    return 0
