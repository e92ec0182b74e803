"""The CLI discovers every subcommand, gives --help, and turns a MiracleError into one line and exit 2."""

from __future__ import annotations

import argparse
import subprocess
import sys

import pytest

from pipeline import cli
from pipeline.graph import STAGES, Stage, order
from schemas.errors import InputError


def test_every_stage_has_a_subcommand() -> None:
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    missing = {s.command for s in STAGES} - set(sub.choices)
    assert not missing, f"stages without a subcommand: {sorted(missing)}"
    for name, subparser in sub.choices.items():
        assert subparser.format_help().strip(), name


def test_error_becomes_one_line(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    def boom(_args: argparse.Namespace) -> int:
        raise InputError("raw/x.csv: not a DeFINE movement file; check the path")

    parser = cli.build_parser()
    original = parser.parse_args

    def parse(argv: object = None) -> argparse.Namespace:
        ns = original(["graph"])
        ns.func = boom
        return ns

    monkeypatch.setattr(cli, "build_parser", lambda: parser)
    monkeypatch.setattr(parser, "parse_args", parse)
    assert cli.main(["graph"]) == 2
    err = capsys.readouterr().err
    assert err == "miracle graph: error: raw/x.csv: not a DeFINE movement file; check the path\n"


def test_python_m_pipeline_runs() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "pipeline", "graph"], capture_output=True, text=True, check=True
    )
    assert out.stdout.splitlines()[0].startswith("simulate")


def test_graph_order_puts_inputs_first() -> None:
    names = [s.name for s in order()]
    assert names.index("ingest") < names.index("train") < names.index("export") < names.index("validate-go1")
    cyclic = (Stage("a", "a", ("y",), ("x",), ""), Stage("b", "b", ("x",), ("y",), ""))
    with pytest.raises(ValueError, match="cycle"):
        order(cyclic)
