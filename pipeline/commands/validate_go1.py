"""``miracle validate-go1 POLICY --out REPORT``: the policy on a simulated Unitree Go1 (MuJoCo)."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from pipeline.options import add_config_options, build_config

__all__ = ["HELP", "register"]

HELP = "validate a policy artifact on a simulated Unitree Go1 walking to a light"

_EPILOG = """\
The Go1 is MuJoCo Menagerie's unitree_go1 when MENAGERIE_ROOT (a folder holding unitree_go1/) or the
Menagerie cache (MENAGERIE_CACHE_DIR, else the package's default) has it; nothing is downloaded. Otherwise
a built-in model with the same parameters is used (--model builtin forces it, --model menagerie requires
Menagerie's).

Writes REPORT/summary.json (schema miracle.go1_summary), REPORT/paths.png, REPORT/index.html,
REPORT/episodes/<scenario>__<controller>.mcap and REPORT/scenarios/<scenario>.json. A rerun keeps the
scenarios already finished with the same settings.

examples:
  miracle validate-go1 out/policy --out out/go1
  miracle validate-go1 out/policy --out out/go1-lab --scenarios lab_scenarios.json --workers 2
"""


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from stages.validate_go1.config import Go1Config  # noqa: PLC0415 - built only when chosen

    parser = sub.add_parser(
        "validate-go1",
        help=HELP,
        description=(
            "Run the policy on a MuJoCo Go1 (trot gait, light sensing, planning on the policy's grid) over "
            "a suite of scenarios (a light hanging by the goal, and a hidden goal the light circles), beside "
            "chase, running-mean, circle-fit, oracle and random-walk baselines."
        ),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_config_options(parser, Go1Config)
    parser.set_defaults(func=_run)


def _env_path(name: str) -> Path | None:
    value = os.environ.get(name)
    return Path(value) if value else None


def _run(args: argparse.Namespace) -> int:
    from pipeline.runrecord import record_run  # noqa: PLC0415 - loaded to run
    from stages.validate_go1 import Go1Config, run  # noqa: PLC0415 - the stage loads when the command runs

    config = build_config(
        Go1Config,
        args,
        menagerie_root=_env_path("MENAGERIE_ROOT"),
        menagerie_cache=_env_path("MENAGERIE_CACHE_DIR"),
    )
    with record_run("validate-go1", config, config.out):
        result = run(config)
    s = result.summary
    base = ", ".join(f"{k} {v['success_rate']:.0%}" for k, v in s["baselines"].items())
    hidden = s["headline"]["policy"]
    if hidden["episodes"]:
        lo, hi = hidden["success_ci95"]
        print(
            f"validate-go1: hidden-goal scenarios ({hidden['episodes']}, the headline): policy "
            f"{hidden['success_rate']:.0%} (95% CI {lo:.0%}-{hi:.0%}), SPL {hidden['spl']:.2f}"
        )
    print(
        f"validate-go1: success {s['successes']}/{s['episodes']} ({s['success_rate']:.1%}), "
        f"SPL {s['spl']:.3f}, falls {s['falls']}, wall contacts {s['wall_contacts']}, "
        f"real-time factor {s['real_time_factor']:.1f}x"
        f"{'; baselines ' + base if base else ''}; model {s['model']['source']}; "
        f"{result.ran} scenario(s) run, {result.kept} kept; report {config.out / 'index.html'}"
    )
    return 0
