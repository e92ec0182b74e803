"""``miracle validate-go1 POLICY --out REPORT``: the policy on a simulated Unitree Go1 (MuJoCo)."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from pipeline.runrecord import record_run
from stages.validate_go1 import BASELINES, Go1Config, run

__all__ = ["register"]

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


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "validate-go1",
        help="validate a policy artifact on a simulated Unitree Go1 walking to a light",
        description=(
            "Run the policy on a MuJoCo Go1 (trot gait, light sensing, planning on the policy's grid) over "
            "a suite of scenarios (a light hanging by the goal, and a hidden goal the light circles), beside "
            "chase, running-mean, circle-fit, oracle and random-walk baselines."
        ),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "policy", type=Path, metavar="POLICY", help="policy folder written by `miracle export`"
    )
    parser.add_argument("--out", type=Path, required=True, metavar="REPORT", help="report folder")
    parser.add_argument(
        "--scenarios", type=Path, metavar="FILE", help="scenarios JSON (schemas/json/miracle.scenarios.json)"
    )
    parser.add_argument("--model", choices=("auto", "menagerie", "builtin"), default="auto", help="Go1 model")
    parser.add_argument("--seed", type=int, default=0, help="draws the default suite and the sensor noise")
    parser.add_argument(
        "--suite-size", type=int, default=12, help="static-light scenarios in the default suite"
    )
    parser.add_argument(
        "--hidden-size", type=int, default=24, help="hidden-goal scenarios in the default suite"
    )
    parser.add_argument("--timeout", type=float, default=60.0, help="simulated seconds per episode")
    parser.add_argument(
        "--humans",
        type=Path,
        metavar="DATASET",
        help="dataset whose held-out test trials become scenarios too",
    )
    parser.add_argument("--human-trials", type=int, default=8, help="scenarios built from human trials")
    parser.add_argument(
        "--baselines",
        default=",".join(BASELINES),
        help=f"comma-separated baselines ({', '.join(BASELINES)}) or ''",
    )
    parser.add_argument("--executor", choices=("serial", "local", "ray"), default="local")
    parser.add_argument("--workers", type=int, default=2, help="scenarios simulated at once")
    parser.add_argument("--no-record", action="store_true", help="do not write the per-episode MCAP files")
    parser.add_argument("--no-resume", action="store_true", help="rerun every scenario")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=_run)


def _env_path(name: str) -> Path | None:
    value = os.environ.get(name)
    return Path(value) if value else None


def _run(args: argparse.Namespace) -> int:
    config = Go1Config(
        policy=args.policy,
        out=args.out,
        scenarios=args.scenarios,
        model=args.model,
        menagerie_root=_env_path("MENAGERIE_ROOT"),
        menagerie_cache=_env_path("MENAGERIE_CACHE_DIR"),
        seed=args.seed,
        suite_size=args.suite_size,
        hidden_size=args.hidden_size,
        timeout_s=args.timeout,
        humans=args.humans,
        human_trials=args.human_trials,
        baselines=tuple(b.strip() for b in args.baselines.split(",") if b.strip()),
        executor=args.executor,
        workers=args.workers,
        record=not args.no_record,
        resume=not args.no_resume,
        progress=not args.no_progress,
    )
    with record_run("validate-go1", config, config.out):
        result = run(config)
    s = result.summary
    base = ", ".join(f"{k} {v['success_rate']:.0%}" for k, v in s["baselines"].items())
    hidden = s["groups"].get("hidden_goal")
    if hidden:
        lo, hi = hidden["success_ci95"]
        print(
            f"validate-go1: hidden-goal group: policy {hidden['success_rate']:.0%} (95% CI {lo:.0%}-{hi:.0%})"
        )
    print(
        f"validate-go1: success {s['successes']}/{s['episodes']} ({s['success_rate']:.1%}), "
        f"SPL {s['spl']:.3f}, falls {s['falls']}, wall contacts {s['wall_contacts']}, "
        f"real-time factor {s['real_time_factor']:.1f}x"
        f"{'; baselines ' + base if base else ''}; model {s['model']['source']}; "
        f"{result.ran} scenario(s) run, {result.kept} kept; report {config.out / 'index.html'}"
    )
    return 0
