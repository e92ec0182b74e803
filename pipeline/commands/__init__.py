"""One module per ``miracle`` subcommand (``validate_go1.py`` is ``miracle validate-go1``).

``miracle --help`` and ``miracle <command> --help`` must stay fast and import none of torch, mujoco,
matplotlib, ray or aiohttp (``tests/pipeline/test_startup.py`` checks every module found here). A command
module therefore follows this pattern::

    \"\"\"``miracle tiers DATASET``: curriculum tiers by trial index.\"\"\"

    from __future__ import annotations

    import argparse

    from pipeline.options import add_config_options, build_config

    __all__ = ["HELP", "register"]

    HELP = "assign curriculum tiers by trial index"  # the line `miracle --help` lists


    def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
        from stages.tiers.config import TiersConfig  # noqa: PLC0415 - built only when chosen

        parser = sub.add_parser("tiers", help=HELP, description="...")
        add_config_options(parser, TiersConfig)
        parser.set_defaults(func=_run)


    def _run(args: argparse.Namespace) -> int:
        from stages.tiers import TiersConfig, run  # noqa: PLC0415 - the stage loads when the command runs

        result = run(build_config(TiersConfig, args))
        ...
        return 0

- At module level import only the standard library and ``pipeline.options``: ``miracle --help`` imports
  every command module to list it.
- ``HELP`` is the one-line help. With it, :func:`pipeline.cli.build_parser` calls ``register`` only for
  the command being run (the others are listed by ``HELP`` alone); a module without ``HELP`` is always
  registered in full, so its ``register`` must be cheap too.
- ``register`` imports the stage's *config* module (``stages.<stage>.config``), which must itself import
  nothing heavy: stage packages load their heavy modules lazily (:mod:`stages.common.lazy`).
- ``_run`` imports the stage (its ``run``, its result types) and returns the exit code.
"""
