"""``miracle tiers DATASET``: curriculum tiers by trial index, written into the manifest."""

from __future__ import annotations

import argparse

from pipeline.options import add_config_options, build_config

__all__ = ["HELP", "register"]

HELP = "assign curriculum tiers by trial index or score (manifest.json, splits.json, reports/tiers.*)"


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from stages.tiers.config import TiersConfig  # noqa: PLC0415 - built only when chosen

    parser = sub.add_parser(
        "tiers",
        help=HELP,
        description=(
            "Split the episodes into tiers by trial number (--tier-by index, tier 1 = the latest trials) or "
            "by score (--tier-by quality, tier 1 = the highest-scoring episodes, so best-first trains on the "
            "best first). Writes the "
            "tier of every episode and a `tiers` section into DATASET/manifest.json, and a summary table "
            "and a PNG of the paths per tier under DATASET/reports/, and the participant folds (training's "
            "first draw: people who share a layout kept together) and the recommended split (it holds "
            "layouts out, the same for any pseudonym key) into DATASET/splits.json."
        ),
    )
    add_config_options(parser, TiersConfig)
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from stages.tiers import TiersConfig, run  # noqa: PLC0415 - the stage loads when the command runs

    config = build_config(TiersConfig, args)
    result = run(config)
    print(result.text)
    print(f"tiers: manifest updated; report {result.report}, figure {result.figure}")
    print(f"tiers: participant splits {result.splits or 'not written (fewer than two participants)'}")
    return 0
