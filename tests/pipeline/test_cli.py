"""The CLI discovers every subcommand, gives --help, and turns a MiracleError into one line and exit 2."""

from __future__ import annotations

import argparse
import subprocess
import sys

import pytest

from pipeline import cli
from pipeline.graph import STAGES
from schemas.errors import InputError


def test_every_stage_has_a_subcommand_with_its_own_help(capsys: pytest.CaptureFixture[str]) -> None:
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    missing = {s.command for s in STAGES} - set(sub.choices)
    assert not missing, f"stages without a subcommand: {sorted(missing)}"
    for name in sub.choices:
        with pytest.raises(SystemExit) as exit_:
            cli.main([name, "--help"])
        out = capsys.readouterr().out
        assert exit_.value.code == 0, name
        assert out.startswith(f"usage: miracle {name} "), name
        assert "--help" in out and (name == "graph" or len(out.splitlines()) > 5), name


def test_error_becomes_one_line(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    def boom(_args: argparse.Namespace) -> int:
        raise InputError("raw/x.csv: not a DeFINE movement file; check the path")

    parser = cli.build_parser()
    original = parser.parse_args

    def parse(argv: object = None) -> argparse.Namespace:
        ns = original(["graph"])
        ns.func = boom
        return ns

    monkeypatch.setattr(cli, "build_parser", lambda *_a: parser)
    monkeypatch.setattr(parser, "parse_args", parse)
    assert cli.main(["graph"]) == 2
    err = capsys.readouterr().err
    assert err == "miracle graph: error: raw/x.csv: not a DeFINE movement file; check the path\n"


def test_python_m_pipeline_runs() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "pipeline", "graph"], capture_output=True, text=True, check=True
    )
    assert out.stdout.splitlines()[0].startswith("simulate")
