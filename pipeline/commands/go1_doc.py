"""``miracle go1-doc``: docs/GO1.md's measured-result tables from validate-go1 reports (``--check``)."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from pathlib import Path

from pipeline.commands._report import report_update
from pipeline.go1_doc import REPORTS, markers, update_doc
from pipeline.options import add_config_options, build_config

__all__ = ["HELP", "Go1DocConfig", "register"]

HELP = "regenerate docs/GO1.md's measured-result tables from validate-go1 reports (--check: fail on drift)"


@dataclass(frozen=True)
class Go1DocConfig:
    """What ``miracle go1-doc`` does (``pipeline.go1_doc``)."""

    doc: Path = field(default=Path("docs/GO1.md"), metadata={"help": "the doc holding the go1 markers"})
    check: bool = field(
        default=False, metadata={"help": "write nothing; exit 1 when the doc differs from the reports"}
    )


def _report(text: str) -> tuple[str, Path]:
    name, sep, folder = text.partition("=")
    if not sep or not name or not folder:
        raise argparse.ArgumentTypeError(f"{text!r}: expected NAME=DIR (names: {', '.join(REPORTS)})")
    if name not in REPORTS:
        raise argparse.ArgumentTypeError(f"{name!r}: unknown report name (names: {', '.join(REPORTS)})")
    return name, Path(folder)


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    begin, end = markers("NAME")
    parser = sub.add_parser(
        "go1-doc",
        help=HELP,
        description=(
            f"Replace everything between each {begin} and {end} pair in the doc with tables generated from "
            "the named reports' summary.json. Required: default (the default suite), zeros (the "
            "--ablate-reward zeros run), new (the new rooms); optional: new_chase (a new-rooms run adding "
            "the controllers new lacks), humans (the human-likeness table; default: default)."
        ),
    )
    add_config_options(parser, Go1DocConfig)
    parser.add_argument(
        "--report",
        dest="report",
        action="append",
        type=_report,
        default=[],
        metavar="NAME=DIR",
        help="a validate-go1 report folder by name (repeat; names: " + ", ".join(REPORTS) + ")",
    )
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    config = build_config(Go1DocConfig, args)
    folders = dict(args.report)
    outcome = update_doc(config.doc, folders, check=config.check)
    used = ", ".join(f"{n}={folders[n]}" for n in outcome.reports)
    return report_update(
        "go1-doc",
        config.doc,
        changed=outcome.changed,
        check=config.check,
        source=f"the reports ({used})",
        fix="run without --check",
    )
