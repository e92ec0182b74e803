"""``miracle ingest RAW --out DATASET --key KEY``: raw DeFINE logs -> anonymised MCAP episodes."""

from __future__ import annotations

import argparse
import sys

from pipeline.options import add_config_options, build_config

__all__ = ["HELP", "register"]

HELP = "raw DeFINE logs -> anonymised MCAP episodes + manifest"

_EPILOG = """\
RAW is a DeFINE study folder: <experiment>/<ppid>/S<nnn>/ session folders (several experiments allowed),
each with player_movement_T<ttt>.csv files, trial_results.csv, participant_details.json, notes.json,
log.csv and the settings copies. RAW is only read.

Writes DATASET/episodes/<pseudonym>_S<sss>_T<ttt>.mcap, DATASET/manifest.json and
DATASET/reports/ingest_report.json (docs/FORMAT.md). Participant ids become keyed pseudonyms
(HMAC-SHA256 with the key file), ages become bands, free text and log.csv are dropped, quasi-identifiers
are made k-anonymous. The same input and key give byte-identical output.

Exit 0 when at least one episode was written; 2 with a one-line reason otherwise.

examples:
  miracle ingest ../shared/define-sample --out out/dataset --key ~/.miracle/pseudonym.key --new-key
  miracle ingest out/raw --out out/dataset --key out/secrets/pseudonym.key --truth out/truth/ground_truth.json
"""


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from stages.ingest.config import IngestConfig  # noqa: PLC0415 - built only when chosen

    parser = sub.add_parser(
        "ingest",
        help=HELP,
        description="Turn a DeFINE study folder into an anonymised MCAP dataset (one episode per trial).",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_config_options(parser, IngestConfig)
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from stages.ingest import IngestConfig, run  # noqa: PLC0415 - the stage loads when the command runs

    config = build_config(IngestConfig, args, progress=args.progress and sys.stderr.isatty())
    result = run(config)
    print(result.summary())
    return 0
