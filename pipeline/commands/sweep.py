"""``miracle sweep DATASET --out SWEEP --grid GRID``: a grid of training runs, one comparison table."""

from __future__ import annotations

import argparse
import sys

from pipeline.options import add_config_options, build_config

__all__ = ["HELP", "register"]

HELP = "a grid of cross-validated training runs (tiers x seeds x curricula x features x stimulus)"

_EPILOG = """\
Each run is one cross-validated `miracle train` (K folds over participants, baselines on the same held-out
episodes). GRID is a JSON file, JSON text, or inline axes separated by ';' (each axis takes comma-separated
values):
  tiers=3,10/20      how to cut curriculum tiers: a count, edges (10/20), or `data` (DATASET's own tiers)
  seeds=0,1,2        training seeds (weights, batch order, bootstrap; the folds are the same for every seed)
  curricula=best-first,worst-first,none
  features=relative,full,position
  stimulus=causal,centre   the cue as seen so far, or the oracle reference (the track's circle centre)
  NAME=VALUE         any other `miracle train` setting shared by every run, by its field name
                     (folds=5, epochs=8, bc_epochs=100, success_radius_m=0.5, ablation=true, ...)
A JSON grid has the same keys, the shared settings under "train":
  {"tiers": [3], "features": ["relative", "position"], "train": {"folds": 5}}

Writes SWEEP/runs/<run>/ (one training run each, as `miracle train` writes it), SWEEP/datasets/tiers-<n>/
(DATASET's episodes hard-linked, tiered for the grid; DATASET itself is never written), SWEEP/sweep.json
(the plan) and, once every run has finished, SWEEP/table.csv (every cross-validated figure of every run:
mean and 95% CI), table.md, comparison.png and index.html. Rerunning resumes: finished training stages
are kept. Runs are tasks of the executor: `local` (a process pool), `ray` (Ray tasks: RAY_ADDRESS's
cluster, else a local Ray instance; see docs/RAY.md) or `serial`; the outputs are the same bytes whichever
runs them.

examples:
  miracle sweep out/dataset --out out/sweep --grid 'tiers=3;features=relative,position;folds=5'
  RAY_ADDRESS=head:6379 miracle sweep /shared/ds --out /shared/sweep --grid g.json --executor ray --workers 32
"""


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from stages.sweep.config import SweepConfig  # noqa: PLC0415 - built only when chosen

    parser = sub.add_parser(
        "sweep",
        help=HELP,
        description="Train each point of a grid as executor tasks; compare their cross-validated figures.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_config_options(parser, SweepConfig)
    parser.add_argument("--grid", required=True, metavar="GRID", help="grid file or inline axes (see below)")
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    # The wiring imports the training stage (torch): only when a sweep runs, not for every `miracle` call.
    from pipeline.sweep import run_sweep  # noqa: PLC0415
    from stages.sweep import SweepConfig, parse_grid  # noqa: PLC0415

    config = build_config(
        SweepConfig, args, grid=parse_grid(args.grid), progress=args.progress and sys.stderr.isatty()
    )
    result = run_sweep(config)
    print(result.summary())
    return 0
