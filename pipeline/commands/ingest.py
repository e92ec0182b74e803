"""``miracle ingest RAW --out DATASET --key KEY``: raw DeFINE logs -> anonymised MCAP episodes."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from stages.ingest import IngestConfig, run

__all__ = ["register"]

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


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "ingest",
        help="raw DeFINE logs -> anonymised MCAP episodes + manifest",
        description="Turn a DeFINE study folder into an anonymised MCAP dataset (one episode per trial).",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("raw", type=Path, metavar="RAW", help="DeFINE study folder (read-only)")
    parser.add_argument("--out", type=Path, required=True, metavar="DATASET", help="output dataset folder")
    parser.add_argument(
        "--key",
        type=Path,
        required=True,
        metavar="FILE",
        help="pseudonym key file (secret; must lie outside DATASET; never written into it)",
    )
    parser.add_argument(
        "--new-key", action="store_true", help="create the key file (mode 0600) if it does not exist"
    )
    parser.add_argument(
        "--truth", type=Path, metavar="FILE", help="simulator ground truth (miracle simulate --truth-out)"
    )
    parser.add_argument(
        "--executor", choices=("local", "ray", "serial"), default="local", help="where sessions are processed"
    )
    parser.add_argument("--workers", type=int, default=1, metavar="N", help="parallel workers (default 1)")
    parser.add_argument(
        "--k", type=int, default=3, help="k-anonymity of age band, gender, degree (default 3)"
    )
    parser.add_argument(
        "--age-band", type=int, default=10, metavar="YEARS", help="age band width (default 10)"
    )
    parser.add_argument(
        "--add",
        action="store_true",
        help="add RAW's new sessions to the existing DATASET (same key): earlier files stay unchanged",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    config = IngestConfig(
        raw=args.raw,
        out=args.out,
        key=args.key,
        new_key=args.new_key,
        truth=args.truth,
        executor=args.executor,
        workers=args.workers,
        k=args.k,
        age_band_years=args.age_band,
        progress=not args.no_progress and sys.stderr.isatty(),
        add=args.add,
    )
    result = run(config)
    print(result.summary())
    return 0
