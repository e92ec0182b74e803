"""``miracle train DATASET --out RUN``: deep maximum causal entropy IRL per curriculum stage."""

from __future__ import annotations

import argparse
from pathlib import Path

from pipeline.runrecord import record_run
from stages.common.nav.mdp import FEATURE_KINDS
from stages.train import CURRICULA, TrainConfig, run

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:
    d = TrainConfig
    parser = sub.add_parser(
        "train",
        help="deep MaxEnt IRL per curriculum tier, evaluated on held-out participants",
        description=(
            "Train the reward network by maximum causal entropy IRL on the tiered dataset (run `miracle "
            "tiers` first), one curriculum stage at a time with a checkpoint per stage (a rerun resumes), "
            "plus the curriculum ablation, behaviour cloning and uniform baselines. Writes RUN/run.json, "
            "model.npz, metrics.json, figures/ and report.html."
        ),
    )
    parser.add_argument("dataset", type=Path, help="dataset folder (ingested and tiered)")
    parser.add_argument("--out", type=Path, required=True, help="run folder")
    parser.add_argument(
        "--curriculum", choices=CURRICULA, default=d.curriculum, help="main order (best-first)"
    )
    parser.add_argument(
        "--features",
        choices=FEATURE_KINDS,
        default=d.features,
        help="relative (default): stimulus-relative + wall; full: + absolute position; position: the paper's",
    )
    parser.add_argument(
        "--epochs",
        type=int,
        default=d.epochs,
        help="epochs per stage (30; the paper's 100 over-fits the stop)",
    )
    parser.add_argument(
        "--ablation-epochs",
        type=int,
        default=d.ablation_epochs,
        help="epochs per stage of each ablation order (30; equal to --epochs shares the main order's work)",
    )
    parser.add_argument("--no-ablation", action="store_true", help="train only the main order")
    parser.add_argument("--lr", type=float, default=d.lr, help="Adam learning rate of the networks (1e-3)")
    parser.add_argument(
        "--cost-lr", type=float, default=d.cost_lr, help="learning rate of the move costs (0.05)"
    )
    parser.add_argument("--batch-size", type=int, default=d.batch_size, help="episodes per Adam step (32)")
    parser.add_argument("--horizon", type=int, default=d.horizon, help="fixed horizon cap in moves (48)")
    parser.add_argument("--dt", type=float, default=d.dt, help="resampling step in seconds (0.1)")
    parser.add_argument(
        "--cell-size", type=float, default=d.cell_size_m, help="grid cell size in metres (0.5)"
    )
    parser.add_argument(
        "--heldout", type=int, default=d.heldout_participants, help="held-out participants (3)"
    )
    parser.add_argument("--seed", type=int, default=d.seed, help="seed of weights, split and order (0)")
    parser.add_argument(
        "--workers", type=int, default=d.workers, help="processes: orders train in parallel (2)"
    )
    parser.add_argument("--no-resume", action="store_true", help="ignore checkpoints of an earlier run")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    config = TrainConfig(
        dataset=args.dataset,
        out=args.out,
        curriculum=args.curriculum,
        features=args.features,
        epochs=args.epochs,
        ablation=not args.no_ablation,
        ablation_epochs=args.ablation_epochs,
        lr=args.lr,
        cost_lr=args.cost_lr,
        batch_size=args.batch_size,
        horizon=args.horizon,
        dt=args.dt,
        cell_size_m=args.cell_size,
        heldout_participants=args.heldout,
        seed=args.seed,
        resume=not args.no_resume,
        workers=args.workers,
        progress=not args.no_progress,
    )
    with record_run("train", config, config.out):
        result = run(config)
    h = result.metrics["heldout"]
    for unit, label in (("nll_per_step", "per 0.1 s step"), ("nll_per_move", "per move")):
        n = h[unit]
        print(
            f"train: held-out NLL {label}: irl {n['irl']:.3f}  bc {n['bc']:.3f}  uniform {n['uniform']:.3f}"
        )
    s = h["success_rate"]
    print(f"train: success (greedy) irl {s['irl']:.2f}  bc {s['bc']:.2f}  humans {s['humans']:.2f}")
    for row in result.metrics["curriculum"]:
        r = row["heldout"]
        nll, ok = r["nll_per_move"]["irl"], r["success_rate"]["irl"]
        print(f"train: ablation {row['order']:<11} NLL/move {nll:.3f}  success {ok:.2f}")
    print(f"train: run in {result.out} (report.html)")
    return 0
