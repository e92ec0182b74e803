"""``miracle study``: populations x CV repeats x folds x models -> OUT/summary.json and OUT/report.html."""

from __future__ import annotations

import argparse
from typing import Any

from pipeline.options import add_config_options, build_config
from pipeline.study_config import StudyConfig

__all__ = ["register"]


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser(
        "study",
        help="the whole study: simulated populations x CV repeats x folds x models (summary.json, report)",
        description=(
            "For every population (a simulated strategy): simulate, ingest with the population's own "
            "fresh key, tier, and train twice on the same folds (the default features, and --features "
            "circle), each with --repeats repeats of --folds folds that hold layouts out. Writes "
            "OUT/summary.json (schema miracle.study_summary), OUT/report.html and OUT/figures/. With "
            "--real RAW the real DeFINE participant is scored by every population's run (reported, never "
            "tuned on). Reruns skip what is done."
        ),
    )
    add_config_options(parser, StudyConfig)
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from pipeline.study import run_study  # noqa: PLC0415 - the stages (torch) load when the study runs

    result = run_study(build_config(StudyConfig, args))
    for name, pop in result.record["populations"].items():
        irl = pop["models"]["irl"]
        print(
            f"study: {name:<7} IRL success {_fig(irl.get('success'))}, strategy success "
            f"{_fig(irl.get('strategy_success'))}, NLL/move {_fig(irl.get('nll_per_move'), 3)}; "
            f"irl-bc NLL {_fig(pop['paired'].get('irl-bc', {}).get('nll_per_move'), 3)}"
        )
    print(f"study: {result.summary} and {result.report}")
    return 0


def _fig(fig: dict[str, Any] | None, digits: int = 2) -> str:
    if not fig or fig.get("mean") is None:
        return "-"
    lo, hi = fig["ci95"]
    return f"{fig['mean']:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"
