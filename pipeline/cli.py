"""The ``miracle`` command line.

Each subcommand lives in its own module under ``pipeline/commands/`` and exposes
``register(subparsers) -> None``, which adds an ``argparse`` parser whose ``func`` default takes the parsed
``Namespace`` and returns an exit code, and ``HELP``, its one-line help. Modules are discovered, so adding a
stage never edits this file. Only the command being run is registered in full (its config imported); the
others are listed by ``HELP``: ``miracle --help`` imports no stage (the pattern: ``pipeline/commands/``).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

from pipeline import __version__, commands
from schemas.errors import MiracleError

__all__ = ["build_parser", "main"]


def _command_name(module: str) -> str:
    return module.replace("_", "-")


def _chosen(argv: Sequence[str]) -> str:
    """The subcommand ``argv`` names (the top-level options take no values), or ``""``."""
    return next((a for a in argv if not a.startswith("-")), "")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The top-level parser with every discovered subcommand; with ``command``, only that one is registered
    in full and the others (those with a ``HELP``) by their help line, so that their configs and stages
    are not imported."""
    parser = argparse.ArgumentParser(
        prog="miracle",
        description=(
            "MIRACLE pipeline: DeFINE VR logs -> anonymised MCAP episodes -> curriculum tiers -> "
            "deep MaxEnt IRL -> policy artifact -> MuJoCo Go1 validation."
        ),
        epilog="Run `miracle <command> --help` for a command's options.",
    )
    parser.add_argument("--version", action="version", version=f"miracle {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="<command>", required=True)
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        name = _command_name(info.name)
        if command is not None and name != command and hasattr(module, "HELP"):
            sub.add_parser(name, help=module.HELP)  # listed by `miracle --help`; never parsed
        else:
            module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Parse ``argv``, run the subcommand, turn a :class:`MiracleError` into one line and exit code 2."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(_chosen(argv))
    args = parser.parse_args(argv)
    try:
        code: int = args.func(args)
    except MiracleError as err:
        print(f"miracle {args.command}: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            f"miracle {args.command}: interrupted; rerun to resume (finished outputs are kept)",
            file=sys.stderr,
        )
        return 130
    return code
