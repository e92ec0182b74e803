"""``miracle --help`` and ``miracle <command> --help`` import none of the heavy packages (issue 20).

Each command module imports only ``argparse``, ``pipeline.options`` and its stage's config at module level;
the stage itself (torch, mujoco, matplotlib, ray, aiohttp) is imported when the command runs
(``pipeline/commands/__init__.py``). Checked in a fresh interpreter, after each help in turn.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
HEAVY = ("torch", "mujoco", "matplotlib", "ray", "aiohttp")

_DRIVER = textwrap.dedent(
    """
    import argparse, contextlib, io, json, sys
    from pipeline import cli

    heavy = {heavy!r}
    def loaded():
        return sorted(m for m in heavy if m in sys.modules)

    seen = {{}}
    with contextlib.redirect_stdout(io.StringIO()):
        try:
            cli.main(["--help"])
        except SystemExit:
            pass
    seen["--help"] = loaded()
    parser = cli.build_parser("")  # every command by its HELP line: nothing of theirs imported
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name in sorted(sub.choices):
        with contextlib.redirect_stdout(io.StringIO()):
            try:
                cli.main([name, "--help"])
            except SystemExit:
                pass
        seen[name] = loaded()
    print(json.dumps(seen))
    """
)


def test_help_imports_no_heavy_package() -> None:
    out = subprocess.run(
        [sys.executable, "-c", _DRIVER.format(heavy=HEAVY)],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=True,
    )
    seen: dict[str, list[str]] = json.loads(out.stdout)
    assert len(seen) > 10 and "collect" in seen and "train" in seen
    assert seen == {name: [] for name in seen}, "a command's help imported a heavy package (first one shown)"


def test_a_stage_package_gives_its_run_on_first_use() -> None:
    """The stage packages load their heavy modules lazily, yet ``from stages.X import run`` is the function,
    also once the submodule ``stages.X.run`` is imported (``stages/common/lazy.py``)."""
    code = textwrap.dedent(
        """
        import sys
        import stages.collect.config
        assert "aiohttp" not in sys.modules and "stages.collect.run" not in sys.modules
        import stages.collect.run
        import stages.collect
        from stages.collect import CollectServer, serve
        assert stages.collect.serve is serve and callable(serve) and "aiohttp" in sys.modules
        from stages.tiers import run
        from stages.tiers.run import run as same
        assert callable(run) and stages.tiers.run is run and same is run
        assert "run" in dir(stages.tiers)
        try:
            stages.tiers.nope
        except AttributeError as err:
            assert "'stages.tiers' has no attribute 'nope'" in str(err)
        else:
            raise AssertionError("no AttributeError")
        """
    )
    subprocess.run([sys.executable, "-c", code], cwd=REPO, check=True)


def test_every_stage_config_imports_no_heavy_package() -> None:
    """Each ``stages/<stage>/config.py`` (what the options are generated from), after each in turn."""
    configs = sorted(p.parent.name for p in (REPO / "stages").glob("*/config.py"))
    code = textwrap.dedent(
        f"""
        import importlib, json, sys
        seen = {{}}
        for stage in {configs!r}:
            importlib.import_module(f"stages.{{stage}}.config")
            seen[stage] = sorted(m for m in {HEAVY!r} if m in sys.modules)
        print(json.dumps(seen))
        """
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True)
    seen: dict[str, list[str]] = json.loads(out.stdout)
    assert len(seen) >= 10 and "collect" in seen
    assert seen == {stage: [] for stage in seen}
