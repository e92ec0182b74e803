"""``miracle handoff DATASET --out BUNDLE``: a self-contained, verifiable bundle for another lab.

No run record is written into the bundle (every file in it is listed in ``manifest-sha256.txt`` and must
be safe to publish); the bundle's own ``bundle.json`` says how it was made, without paths.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from stages.handoff import FORMATS, HandoffConfig, run
from stages.handoff.config import ORIGINS
from stages.handoff.licence import LICENCES

__all__ = ["register"]


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser(
        "handoff",
        help="bundle a dataset for other labs (episodes, schemas, licence, dataset card, checksums)",
        description=(
            "Write BUNDLE: the dataset's episodes, manifest and reports, the schemas, LICENSE.md, a "
            "dataset card (README.md and index.html, datasheet form, with a figure of every path), "
            "CITATION.cff and CHANGELOG.md, splits.json, info.json and stats.json, the standalone reader "
            "(reader/), Foxglove layouts, optionally rosbag2 bags, and manifest-sha256.txt. Check a copy "
            "with `miracle "
            "verify BUNDLE`; see docs/HANDOFF.md."
        ),
    )
    parser.add_argument(
        "dataset", type=Path, metavar="DATASET", help="dataset folder written by `miracle ingest`"
    )
    parser.add_argument(
        "--out", type=Path, required=True, metavar="BUNDLE", help="bundle folder (replaced if it is a bundle)"
    )
    parser.add_argument(
        "--format",
        choices=FORMATS,
        default="mcap",
        help="mcap: the episodes as ingested; rosbag2: also one rosbag2 bag (MCAP storage) per episode",
    )
    parser.add_argument(
        "--licence",
        choices=sorted(LICENCES),
        default="CC-BY-4.0",
        help="the data licence, the study's choice (default: CC-BY-4.0)",
    )
    parser.add_argument("--title", default=HandoffConfig.title, help="dataset title for the card")
    parser.add_argument("--maintainer", default=HandoffConfig.maintainer, help="who maintains the data")
    parser.add_argument("--contact", default="", help="how to reach the maintainer (e-mail or web page)")
    parser.add_argument("--ethics", default="", help="the study's ethical review, one line, for the card")
    parser.add_argument("--funding", default="", help="who funded the study, one line, for the card")
    parser.add_argument(
        "--origin",
        choices=ORIGINS,
        default="auto",
        help="simulated or recorded data (auto: simulated when the manifest carries ground truth)",
    )
    parser.add_argument(
        "--workers", type=int, default=1, metavar="N", help="processes writing rosbag2 bags (default 1)"
    )
    parser.add_argument(
        "--dataset-version",
        default="",
        metavar="X.Y.Z",
        help="the dataset's semantic version (default: <format version>.<ingest batches - 1>.0)",
    )
    parser.add_argument(
        "--simulation",
        type=Path,
        metavar="FILE",
        help="simulated data: RAW/.miracle-simulate.json, whose seed and settings the card states",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    config = HandoffConfig(
        dataset=args.dataset,
        out=args.out,
        formats=(args.format,),
        licence=args.licence,
        title=args.title,
        maintainer=args.maintainer,
        contact=args.contact,
        origin=args.origin,
        ethics=args.ethics,
        funding=args.funding,
        workers=args.workers,
        dataset_version=args.dataset_version,
        simulation=args.simulation,
        progress=not args.no_progress,
    )
    result = run(config)
    bags = f", {result.bags} rosbag2 bags" if result.bags else ""
    print(f"handoff: {result.episodes} episodes{bags}, {result.files} files -> {result.bundle}")
    print(f"handoff: check a copy with `miracle verify {result.bundle}`")
    return 0
