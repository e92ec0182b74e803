"""``miracle export RUN --out POLICY``: the versioned, numpy-loadable policy artifact."""

from __future__ import annotations

import argparse

from pipeline.options import add_config_options, build_config

__all__ = ["HELP", "register"]

HELP = "export a training run as a versioned policy artifact (policy.json + reward.npz)"


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from stages.export.config import ExportConfig  # noqa: PLC0415 - built only when chosen

    parser = sub.add_parser(
        "export",
        help=HELP,
        description=(
            "Write POLICY/policy.json (format version, features, grid, actions, planner, training data "
            "fingerprint, metrics, sha256 per file) and POLICY/reward.npz (no pickle). Load it with "
            "stages.common.nav.policy.Policy.load (numpy only)."
        ),
    )
    add_config_options(parser, ExportConfig)
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from pipeline.runrecord import record_run  # noqa: PLC0415 - loaded to run
    from stages.export import ExportConfig, run  # noqa: PLC0415 - the stage loads when the command runs

    config = build_config(ExportConfig, args)
    with record_run("export", config, config.out):
        result = run(config)
    print(f"export: {result.policy_json} ({', '.join(sorted(result.files))})")
    return 0
