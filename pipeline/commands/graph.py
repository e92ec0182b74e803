"""``miracle graph``: print the stage graph."""

from __future__ import annotations

import argparse

from pipeline.graph import order

__all__ = ["HELP", "register"]

HELP = "print the stage graph (what each stage reads and writes)"


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("graph", help=HELP)
    parser.set_defaults(func=_run)


def _run(_args: argparse.Namespace) -> int:
    for stage in order():
        ins = ", ".join(stage.inputs) or "-"
        outs = ", ".join(stage.outputs)
        print(f"{stage.name:<13} {ins:>14} -> {outs:<12} {stage.doc}")
    return 0
