"""Options generated from config dataclasses: types, defaults and help come from the fields, once."""

from __future__ import annotations

import argparse
import dataclasses
import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import pytest

from pipeline.options import add_config_options, build_config, cli_fields
from stages.common.runner.executor import EXECUTORS


def _pair(text: str) -> tuple[int, ...]:
    if not text.replace(",", "").isdigit():
        raise ValueError(f"{text!r}: give numbers separated by commas")
    return tuple(int(x) for x in text.split(","))


@dataclass(frozen=True)
class Toy:
    src: Path = field(metadata={"help": "input folder", "positional": True, "flag": "SRC"})
    out: Path = field(metadata={"help": "output folder"})
    count: int = field(default=3, metadata={"help": "how many", "group": "g"})
    edges: tuple[int, ...] = field(default=(), metadata={"help": "edges", "parse": _pair, "group": "g"})
    rate: float = field(default=0.5, metadata={"help": "a share of 100%", "flag": "--share"})
    mode: Literal["a", "b"] = field(default="a", metadata={"help": "the mode"})
    executor: str = field(default="local", metadata={"help": "where", "choices": EXECUTORS})
    truth: Path | None = field(default=None, metadata={"help": "optional file"})
    force: bool = field(default=False, metadata={"help": "do it anyway"})
    progress: bool = field(default=True, metadata={"help": "no progress bar"})
    hidden: int = 7


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="toy")
    add_config_options(parser, Toy)
    return parser


def test_defaults_types_and_switches() -> None:
    config = build_config(Toy, _parser().parse_args(["in", "--out", "o"]))
    assert config == Toy(src=Path("in"), out=Path("o"))
    argv = "in --out o --edges 4,9 --share 0.25 --mode b --truth t.json --executor ray --force --no-progress"
    config = build_config(Toy, _parser().parse_args(argv.split()), hidden=8)
    assert config == Toy(
        Path("in"), Path("o"), 3, (4, 9), 0.25, "b", "ray", Path("t.json"), True, False, hidden=8
    )


def test_help_shows_the_field_defaults_and_hides_fields_without_help() -> None:
    text = " ".join(_parser().format_help().split())
    assert "how many (default: 3)" in text
    assert "a share of 100% (default: 0.5)" in text
    assert "--executor {serial,local,ray}" in text
    assert "--mode {a,b}" in text
    assert "--no-progress no progress bar" in text
    assert "optional file (default" not in text  # no default to show
    assert "--hidden" not in text
    assert [f.name for f in cli_fields(Toy)][-1] == "progress"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["in"], "the following arguments are required: --out"),
        (["in", "--out", "o", "--count", "2", "--edges", "1"], "not allowed with argument"),
        (["in", "--out", "o", "--edges", "x"], "argument --edges: 'x': give numbers separated by commas"),
        (["in", "--out", "o", "--mode", "c"], "invalid choice: 'c'"),
        (["in", "--out", "o", "--count", "many"], "invalid int value: 'many'"),
    ],
)
def test_bad_values_are_usage_errors(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit):
        _parser().parse_args(argv)
    assert message in capsys.readouterr().err


def test_a_type_the_annotation_cannot_give_needs_parse() -> None:
    @dataclass(frozen=True)
    class Bad:
        values: tuple[int, ...] = field(default=(), metadata={"help": "values"})

    with pytest.raises(TypeError, match=r"Bad.values: .* needs metadata 'parse'"):
        add_config_options(argparse.ArgumentParser(), Bad)


#: command module -> its config class and the arguments it cannot run without
COMMANDS: dict[str, tuple[str, list[str]]] = {
    "ingest": ("stages.ingest.config:IngestConfig", ["raw", "--out", "o", "--key", "k"]),
    "simulate": ("stages.simulate.config:SimulateConfig", ["--out", "o", "--truth-out", "t.json"]),
    "verify": ("stages.verify.config:VerifyConfig", ["."]),
    "tiers": ("stages.tiers.config:TiersConfig", ["ds"]),
    "export": ("stages.export.config:ExportConfig", ["run", "--out", "o"]),
    "sweep": ("stages.sweep.config:SweepConfig", ["ds", "--out", "o", "--grid", "seeds=0"]),
    "train": ("stages.train.config:TrainConfig", ["ds", "--out", "o"]),
    "validate_go1": ("stages.validate_go1.config:Go1Config", ["policy", "--out", "o"]),
    "handoff": ("stages.handoff.config:HandoffConfig", ["ds", "--out", "o"]),
}


def _load(spec: str) -> Any:
    module, name = spec.split(":")
    return getattr(importlib.import_module(module), name)


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_command_defaults_are_the_config_defaults(command: str) -> None:
    """Every option of a converted command takes its default from the config field of the same name."""
    config_cls, argv = _load(COMMANDS[command][0]), COMMANDS[command][1]
    sub = argparse.ArgumentParser().add_subparsers()
    importlib.import_module(f"pipeline.commands.{command}").register(sub)
    parser = next(iter(sub.choices.values()))
    args = vars(parser.parse_args(argv))
    fields = {f.name: f for f in cli_fields(config_cls)}
    assert fields, f"{command}: no config field is an option"
    for name, f in fields.items():
        if f.default is not dataclasses.MISSING:
            assert args[name] == f.default, f"{command} {name}: {args[name]!r} != {f.default!r}"
