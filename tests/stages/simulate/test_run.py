"""Determinism, the output-folder guard, configuration errors, random-goal sessions and builds."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from pipeline.commands import simulate as simulate_command
from stages.simulate import MARKER, SimulateConfig, SimulateResult
from stages.simulate.errors import OutputNotEmptyError, SimulateConfigError
from stages.simulate.settings import SCENARIO1_GOALS
from tests.stages.simulate.conftest import simulate
from tests.stages.simulate.helpers import goals, sessions

TINY = {"participants": 2, "n_training": 2, "n_testing": 2}


def _tree(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_byte_identical_reruns_and_seeds_differ(tmp_path: Path) -> None:
    a = simulate(tmp_path / "a", seed=7, **TINY)
    first = _tree(a.out), a.truth_out.read_bytes()
    again = simulate(tmp_path / "a", seed=7, **TINY)  # rerun over its own previous output
    assert (_tree(again.out), again.truth_out.read_bytes()) == first
    other = simulate(tmp_path / "b", seed=7, **TINY)
    assert _tree(other.out) == first[0]
    changed = simulate(tmp_path / "c", seed=8, **TINY)
    assert _tree(changed.out) != first[0]


def test_participants_do_not_depend_on_study_size(tmp_path: Path) -> None:
    two = simulate(tmp_path / "two", seed=3, random_goal_share=0.0, **TINY)
    three = simulate(tmp_path / "three", seed=3, random_goal_share=0.0, **{**TINY, "participants": 3})
    shared = {k: v for k, v in _tree(two.out).items() if not k.startswith(".")}
    assert shared.items() <= _tree(three.out).items()


def test_refuses_foreign_folder_unless_forced(tmp_path: Path) -> None:
    (tmp_path / "raw").mkdir()
    (tmp_path / "raw" / "thesis.docx").write_text("mine")
    with pytest.raises(OutputNotEmptyError, match=r"not empty and not a previous simulation.*--force"):
        simulate(tmp_path, **TINY)
    assert not (tmp_path / "truth.json").exists()
    simulate(tmp_path, force=True, **TINY)
    assert (tmp_path / "raw" / "thesis.docx").read_text() == "mine"
    assert sessions(tmp_path / "raw")


def test_rerun_replaces_a_previous_simulation(tmp_path: Path) -> None:
    simulate(tmp_path, **{**TINY, "participants": 3}, random_goal_share=1.0, random_scenario="big")
    simulate(tmp_path, **TINY)
    assert not (tmp_path / "raw" / "big_keyboard").exists()
    assert len(sessions(tmp_path / "raw")) == 2
    marker = json.loads((tmp_path / "raw" / MARKER).read_text())
    assert set(marker) == {"format", "experiments", "participants", "seed", "build"}


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"participants": 0}, "--participants 0"),
        ({"build": "beta"}, "--build 'beta'"),
        ({"random_goal_share": 1.5}, "--random-goal-share 1.5"),
        ({"n_training": 0, "n_testing": 0}, "at least one trial"),
        ({"random_scenario": "my_scenario"}, "no '_'"),
        ({"strategy": "nearest"}, "--strategy 'nearest'"),
        ({"room_min_m": 5.0}, "--room-min 5.0"),
        ({"room_min_m": 11.0, "room_max_m": 10.0}, "min <= max"),
    ],
)
def test_config_errors(tmp_path: Path, kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(SimulateConfigError, match=match):
        SimulateConfig(out=tmp_path / "raw", truth_out=tmp_path / "t.json", **kwargs)  # type: ignore[arg-type]


def test_truth_inside_out_is_refused(tmp_path: Path) -> None:
    with pytest.raises(SimulateConfigError, match="must never sit beside the raw logs"):
        SimulateConfig(out=tmp_path, truth_out=tmp_path / "truth.json")


def test_random_goal_sessions(small_release: SimulateResult, tmp_path: Path) -> None:
    """By default every participant has their own layout in their own room; scenario1 keeps its own."""
    fixed = [list(map(float, g)) for g in SCENARIO1_GOALS]
    randoms = sessions(small_release.out)
    assert {s.parts[-3] for s in randoms} == {"scenario4_keyboard"}
    layouts = []
    for s in randoms:
        gs = [list(map(float, g)) for g in goals(s)]
        room = json.loads((s / "environmentSettings.json").read_text())["room_size"]
        assert 6 <= room[0] == room[2] <= 12 and room[1] == 4
        assert gs != fixed and all(abs(v) <= room[0] / 2 - 1.0 for g in gs for v in g)
        layouts.append((json.dumps(gs), room[0]))
    assert len(set(layouts)) == len(layouts)
    none = simulate(tmp_path / "none", random_goal_share=0.0, **TINY)
    assert {s.parts[-3] for s in sessions(none.out)} == {"scenario1_keyboard"}
    for s in sessions(none.out):
        assert [list(map(float, g)) for g in goals(s)] == fixed
        assert json.loads((s / "environmentSettings.json").read_text())["room_size"] == [10, 4, 10]


def test_mixed_build_has_both_formats(tmp_path: Path) -> None:
    mixed = simulate(tmp_path, build="mixed", participants=3, n_training=1, n_testing=1)
    headers = {(s / "player_movement_T001.csv").read_text().splitlines()[0] for s in sessions(mixed.out)}
    assert headers == {"time,pos_x,pos_z,rot_y", "time,pos_x,pos_z,rot_y,Sound On,Lights On"}
    for s in sessions(mixed.out):
        legacy = (s / "player_movement_T001.csv").read_text().startswith("time,pos_x,pos_z,rot_y\n")
        assert (s / "scoreSettings.json").exists() != legacy


def test_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    parser = argparse.ArgumentParser()
    simulate_command.register(parser.add_subparsers())
    argv = ["simulate", "--out", str(tmp_path / "raw"), "--truth-out", str(tmp_path / "t.json")]
    tiny = ["--participants", "1", "--training-trials", "1", "--test-trials", "1", "--no-progress"]
    args = parser.parse_args([*argv, *tiny, "--build", "legacy", "--seed", "4"])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "1 sessions, 2 trials" in out and "path_length_m" in out
    (tmp_path / "raw" / "notes.txt").write_text("x")
    args = parser.parse_args([*argv, *tiny])
    with pytest.raises(OutputNotEmptyError, match="pass --force"):
        args.func(args)
