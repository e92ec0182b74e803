"""The default suite and scenarios files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import schemas
from stages.validate_go1.errors import ScenarioError
from stages.validate_go1.scenarios import LIGHT_OFFSET, default_suite, load_scenarios


def test_default_suite_is_varied_and_deterministic() -> None:
    suite = default_suite(0)
    assert len(suite) >= 20
    assert suite == default_suite(0) and suite != default_suite(1)
    assert len({s.goal for s in suite}) >= 8 and len({s.start[:2] for s in suite}) >= 4
    assert sum(s.novel for s in suite) >= len(suite) // 3
    assert sum(s.push is not None for s in suite) >= len(suite) // 3
    assert len({s.friction_scale for s in suite}) == len(suite)
    for s in suite:
        assert (
            abs(((s.light[0] - s.goal[0]) ** 2 + (s.light[1] - s.goal[1]) ** 2) ** 0.5 - LIGHT_OFFSET) < 1e-3
        )
        assert s.goal_radius > LIGHT_OFFSET
    doc = {"format_version": 1, "scenarios": [s.to_dict() for s in suite]}
    schemas.validate("miracle.scenarios", doc, "default suite")


def test_file_round_trip(tmp_path: Path) -> None:
    suite = default_suite(3, n=5)
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"format_version": 1, "scenarios": [s.to_dict() for s in suite]}))
    assert load_scenarios(path) == suite


def test_light_height_defaults(tmp_path: Path) -> None:
    path = tmp_path / "s.json"
    one = {"name": "a", "room_size": [6, 6], "start": [0, 0, 0], "light": [1, 1], "goal": [1, 1.1]}
    path.write_text(json.dumps({"format_version": 1, "scenarios": [one]}))
    (s,) = load_scenarios(path)
    assert s.light == (1.0, 1.0, 0.6) and s.goal_radius == 0.3 and s.room_size == (6.0, 6.0)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"start": [9, 0, 0]}, "start .* is not inside"),
        ({"goal": [0, -7]}, "goal .* is not inside"),
        ({"light": [0, 0, 9]}, "light"),
        ({"friction_scale": 10}, "miracle.scenarios"),
        ({"extra": 1}, "miracle.scenarios"),
    ],
)
def test_bad_scenarios_are_refused(tmp_path: Path, change: dict, match: str) -> None:
    base = {"name": "a", "room_size": [10, 10], "start": [0, 0, 0], "light": [1, 1, 0.6], "goal": [1, 1]}
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"format_version": 1, "scenarios": [{**base, **change}]}))
    with pytest.raises(ScenarioError, match=match):
        load_scenarios(path)


def test_duplicate_names_and_unreadable_files(tmp_path: Path) -> None:
    one = {"name": "a", "room_size": [10, 10], "start": [0, 0, 0], "light": [1, 1, 0.6], "goal": [1, 1]}
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"format_version": 1, "scenarios": [one, one]}))
    with pytest.raises(ScenarioError, match="more than once"):
        load_scenarios(path)
    path.write_text("{not json")
    with pytest.raises(ScenarioError, match="not readable JSON"):
        load_scenarios(path)
    with pytest.raises(ScenarioError, match="no such scenarios file"):
        load_scenarios(tmp_path / "missing.json")


def test_the_example_in_docs_is_valid(repo_root: Path, tmp_path: Path) -> None:
    text = (repo_root / "docs" / "GO1.md").read_text(encoding="utf-8")
    start = text.index("```json") + len("```json")
    path = tmp_path / "example.json"
    path.write_text(text[start : text.index("```", start)])
    (s,) = load_scenarios(path)
    assert s.name == "lab-1" and s.obstacles and s.push is not None
