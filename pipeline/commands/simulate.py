"""``miracle simulate``: write the embedded default data (a simulated DeFINE study) and its ground truth."""

from __future__ import annotations

import argparse
from pathlib import Path

from stages.simulate import BUILDS, SimulateConfig, run

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "simulate",
        help="write a simulated DeFINE study (the default data) and its ground truth",
        description=(
            "Simulated participants search for the hidden goal with the fly's help and improve over their "
            "trials. Sessions are written in exactly DeFINE's on-disk format under OUT "
            "(<scenario>_<locomotion>/<ppid>/S001/); the true goal of every trial goes to --truth-out only."
        ),
    )
    parser.add_argument("--out", type=Path, required=True, help="folder for the DeFINE session folders")
    parser.add_argument("--truth-out", type=Path, required=True, help="ground-truth JSON (outside --out)")
    parser.add_argument("--participants", type=int, default=15, help="participants, one session each (15)")
    parser.add_argument("--seed", type=int, default=0, help="random seed; same seed, same bytes (0)")
    parser.add_argument(
        "--build", choices=BUILDS, default="release", help="DeFINE build to imitate (release)"
    )
    parser.add_argument("--training-trials", type=int, default=15, help="trials in the training block (15)")
    parser.add_argument("--test-trials", type=int, default=15, help="trials in the test block (15)")
    parser.add_argument(
        "--random-goal-share",
        type=float,
        default=0.6,
        help="share of sessions with random goals and starts instead of scenario1's fixed ones (0.6)",
    )
    parser.add_argument(
        "--force", action="store_true", help="write into a non-empty folder that is not a simulation"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    config = SimulateConfig(
        out=args.out,
        truth_out=args.truth_out,
        participants=args.participants,
        seed=args.seed,
        build=args.build,
        n_training=args.training_trials,
        n_testing=args.test_trials,
        random_goal_share=args.random_goal_share,
        force=args.force,
        progress=not args.no_progress,
    )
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
