"""``miracle verify DATASET``: re-hash, re-validate and scan a dataset for personal data."""

from __future__ import annotations

import argparse
import sys

from pipeline.options import add_config_options, build_config

__all__ = ["HELP", "register"]

HELP = "re-hash and re-validate a dataset; scan it for personal data"

_EPILOG = """\
Checks, each finding printed as one line '<file>: <problem>':
  - manifest.json parses and matches schemas/json/miracle.manifest.json
  - every listed episode and report exists and has the manifest's SHA-256; nothing unlisted in episodes/
  - every MCAP record is CRC-checked, every message and the 'episode' metadata match their schemas,
    and each episode agrees with its manifest entry
  - file names, the manifest, the report and all decoded MCAP text (messages, metadata, attachments)
    hold no date, absolute time, posix/windows path, e-mail address or DeFINE participant id

A bundle (`miracle handoff`, has manifest-sha256.txt) is checked with the bundle alone: every file
against manifest-sha256.txt (missing, extra, changed), the dataset checks above, croissant.json (lists
exactly the episode files), its schemas, its rosbag2 bags (opened with rosbags) and the personal-data
scan of every text file it adds. Without the pipeline, `python -m miracle_reader verify FOLDER` runs the
same fixity, MCAP and Croissant checks with the reader alone.

Exit 0 when nothing was found, 1 when there are findings, 2 when the folder cannot be verified (a folder
with neither manifest.json nor manifest-sha256.txt is refused at once, in one line).
"""


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from stages.verify.config import VerifyConfig  # noqa: PLC0415 - built only when chosen

    parser = sub.add_parser(
        "verify",
        help=HELP,
        description="Verify a dataset written by `miracle ingest` or a bundle written by `miracle handoff`.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_config_options(parser, VerifyConfig)
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from stages.verify import VerifyConfig, run  # noqa: PLC0415 - the stage loads when the command runs

    result = run(build_config(VerifyConfig, args, progress=args.progress and sys.stderr.isatty()))
    for finding in result.findings:
        print(finding)
    status = "ok" if result.ok else f"{len(result.findings)} finding(s)"
    print(
        f"verify: {status}: {result.episodes_checked} episodes, {result.messages_checked} messages, "
        f"{result.files_checked} files checked in {result.folder}",
        file=sys.stderr if not result.ok else sys.stdout,
    )
    return 0 if result.ok else 1
