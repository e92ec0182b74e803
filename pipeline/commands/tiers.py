"""``miracle tiers DATASET``: curriculum tiers by trial index, written into the manifest."""

from __future__ import annotations

import argparse
from pathlib import Path

from stages.tiers import TiersConfig, run

__all__ = ["register"]


def _edges(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError as err:
        raise argparse.ArgumentTypeError(
            f"{text!r}: give trial numbers separated by commas, e.g. 10,20"
        ) from err


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "tiers",
        help="assign curriculum tiers by trial index (manifest.json + reports/tiers.{json,png})",
        description=(
            "Split the episodes into tiers by trial number, tier 1 = the latest (best) trials. Writes the "
            "tier of every episode and a `tiers` section into DATASET/manifest.json, and a summary table "
            "and a PNG of the paths per tier under DATASET/reports/."
        ),
    )
    parser.add_argument("dataset", type=Path, help="dataset folder written by `miracle ingest`")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--count", type=int, default=3, help="equal-width bins over the trial numbers (3)")
    group.add_argument(
        "--edges", type=_edges, default=(), help="upper trial numbers of the earlier bins: 10,20"
    )
    parser.add_argument("--workers", type=int, default=2, help="processes reading episodes (2)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    config = TiersConfig(
        dataset=args.dataset,
        count=args.count,
        edges=args.edges,
        workers=args.workers,
        progress=not args.no_progress,
    )
    result = run(config)
    print(result.text)
    print(f"tiers: manifest updated; report {result.report}, figure {result.figure}")
    return 0
