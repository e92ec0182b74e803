"""``miracle handoff DATASET --out BUNDLE``: a self-contained, verifiable bundle for another lab.

No run record is written into the bundle (every file in it is listed in ``manifest-sha256.txt`` and must
be safe to publish); the bundle's own ``bundle.json`` says how it was made, without paths.
"""

from __future__ import annotations

import argparse

from pipeline.options import add_config_options, build_config

__all__ = ["HELP", "register"]

HELP = "bundle a dataset for other labs (episodes, schemas, licence, dataset card, checksums)"


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from stages.handoff.config import HandoffConfig  # noqa: PLC0415 - built only when chosen

    parser = sub.add_parser(
        "handoff",
        help=HELP,
        description=(
            "Write BUNDLE: the dataset's episodes, manifest and reports, the schemas, LICENSE.md, a "
            "dataset card (README.md and index.html, datasheet form, with a figure of every path), "
            "CITATION.cff and CHANGELOG.md, splits.json, info.json and stats.json, the standalone reader "
            "(reader/), Foxglove layouts, optionally rosbag2 bags, and manifest-sha256.txt. Check a copy "
            "with `miracle "
            "verify BUNDLE`; see docs/HANDOFF.md."
        ),
    )
    add_config_options(parser, HandoffConfig)
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from stages.handoff import HandoffConfig, run  # noqa: PLC0415 - the stage loads when the command runs

    config = build_config(HandoffConfig, args)
    result = run(config)
    bags = f", {result.bags} rosbag2 bags" if result.bags else ""
    print(f"handoff: {result.episodes} episodes{bags}, {result.files} files -> {result.bundle}")
    print(f"handoff: check a copy with `miracle verify {result.bundle}`")
    return 0
