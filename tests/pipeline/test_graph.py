"""The stage graph (pipeline/graph.py) and the Makefile agree: a target per stage that runs the stage's
subcommand on the Makefile variables of the stage's inputs and outputs, with options the subcommand has,
and the make targets that chain stages (demo, train) run them in the graph's order."""

from __future__ import annotations

import argparse
import importlib
import re
from pathlib import Path

import pytest

from pipeline.graph import STAGES, Stage, order

MAKEFILE = Path(__file__).resolve().parents[2] / "Makefile"
_VARIABLE = re.compile(r"^([A-Z_][A-Z0-9_]*)\s*(?:\?=|:=|=)\s*(.*)$")
_TARGET = re.compile(r"^([^\s:=#][^:=]*):(?!=)([^#]*)")
_REFERENCE = re.compile(r"\$\(([A-Z_][A-Z0-9_]*)\)")


def _makefile() -> tuple[dict[str, str], dict[str, list[str]]]:
    """The Makefile's variables (name -> definition) and targets (name -> recipe lines, then the recipe
    lines of the file targets it depends on, such as ``$(DEFAULT_RAW)/.simulated``)."""
    variables: dict[str, str] = {}
    recipes: dict[str, list[str]] = {}
    prerequisites: dict[str, list[str]] = {}
    current: str | None = None
    for line in MAKEFILE.read_text().splitlines():
        if line.startswith("\t") and current is not None:
            recipes[current].append(line.strip())
            continue
        current = None
        if match := _VARIABLE.match(line):
            variables[match.group(1)] = match.group(2)
        elif match := _TARGET.match(line):
            current = match.group(1).strip()
            recipes[current] = []
            prerequisites[current] = match.group(2).split()
    for target, needs in prerequisites.items():
        recipes[target] += [line for need in needs if "/" in need for line in recipes.get(need, [])]
    return variables, recipes


def _references(text: str, variables: dict[str, str]) -> set[str]:
    """Every variable ``text`` uses, directly or through other variables."""
    found: set[str] = set()
    todo = _REFERENCE.findall(text)
    while todo:
        name = todo.pop()
        if name not in found:
            found.add(name)
            todo.extend(_REFERENCE.findall(variables.get(name, "")))
    return found


def _command_line(stage: Stage, recipes: dict[str, list[str]]) -> str:
    lines = [line for line in recipes[stage.command] if line.startswith(f"$(MIRACLE) {stage.command} ")]
    assert len(lines) == 1, f"make {stage.command}: expected one `$(MIRACLE) {stage.command}` line: {lines}"
    return lines[0]


def _subparser(command: str) -> argparse.ArgumentParser:
    sub = argparse.ArgumentParser().add_subparsers()
    importlib.import_module(f"pipeline.commands.{command.replace('-', '_')}").register(sub)
    return sub.choices[command]


@pytest.mark.parametrize("stage", STAGES, ids=lambda s: s.name)
def test_each_stage_has_a_target_running_it_on_its_artifacts(stage: Stage) -> None:
    variables, recipes = _makefile()
    assert stage.command in recipes, f"no make target {stage.command!r} for stage {stage.name}"
    line = _command_line(stage, recipes)
    used = _references(line, variables)
    for artifact in (*stage.inputs, *stage.outputs):
        name = artifact.upper()
        assert {name, f"DEFAULT_{name}"} & used, f"make {stage.command} does not pass {artifact} ({name})"
    options = set(_subparser(stage.command)._option_string_actions)
    flags = set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", line))
    for name in used:
        flags |= set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", variables.get(name, "")))
    assert flags <= options, f"make {stage.command} passes options `miracle {stage.command}` lacks"


def test_chained_targets_follow_the_graph_order() -> None:
    _, recipes = _makefile()
    rank = {s.command: i for i, s in enumerate(order())}
    demo = [line for line in recipes["demo"] if line.startswith("$(MAKE)")]
    chained = [word for line in demo for word in line.split() if word in rank]
    assert chained == sorted(chained, key=rank.__getitem__) and len(chained) >= 4
    runs = [line.split()[1] for line in recipes["train"] if line.startswith("$(MIRACLE)")]
    assert runs == sorted(runs, key=rank.__getitem__) == ["tiers", "train"]


def test_the_graph_is_ordered_and_refuses_cycles() -> None:
    names = [s.name for s in order()]
    assert names.index("ingest") < names.index("train") < names.index("export") < names.index("validate-go1")
    produced = {"key"}
    for stage in order():
        assert set(stage.inputs) <= produced | set(stage.outputs), stage.name
        produced |= set(stage.outputs)
    cyclic = (Stage("a", "a", ("y",), ("x",), ""), Stage("b", "b", ("x",), ("y",), ""))
    with pytest.raises(ValueError, match="cycle"):
        order(cyclic)
