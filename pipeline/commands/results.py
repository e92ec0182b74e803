"""``miracle results``: README.md's result tables from the runs' JSON (``--check``: compare only)."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from pathlib import Path

from pipeline.commands._report import report_update
from pipeline.options import add_config_options, build_config
from pipeline.results import BEGIN, END, SOURCES, update_readme

__all__ = ["ResultsConfig", "register"]


@dataclass(frozen=True)
class ResultsConfig:
    """What ``miracle results`` does (``pipeline.results``)."""

    readme: Path = field(default=Path("README.md"), metadata={"help": "the README holding the markers"})
    out: Path = field(default=Path("out"), metadata={"help": "folder of the runs (run/, go1/, study/, ...)"})
    check: bool = field(
        default=False, metadata={"help": "write nothing; exit 1 when the README differs from the JSON"}
    )


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    sources = ", ".join(f"OUT/{p}" for p in SOURCES.values())
    parser = sub.add_parser(
        "results",
        help="regenerate README.md's result tables from the runs' JSON (--check: fail on drift)",
        description=(
            f"Replace everything between the lines {BEGIN} and {END} in README with tables generated "
            f"from {sources} (those that exist). The same JSON gives the same bytes."
        ),
    )
    add_config_options(parser, ResultsConfig)
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    config = build_config(ResultsConfig, args)
    outcome = update_readme(config.readme, config.out, check=config.check)
    used = ", ".join(outcome.sources) or "none"
    return report_update(
        "results",
        config.readme,
        changed=outcome.changed,
        check=config.check,
        source=f"{config.out}'s JSON ({used})",
        fix="run `make results`",
    )
