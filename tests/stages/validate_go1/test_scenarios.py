"""Scenarios: the light's motion, the default suite and scenarios files."""

from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

import schemas
from stages.validate_go1.errors import ScenarioError
from stages.validate_go1.scenarios import LightOrbit, Scenario, load_scenarios
from stages.validate_go1.suite import HIDDEN_GOAL_RADIUS, LIGHT_OFFSET, default_suite


def test_the_orbiting_light_circles_the_goal_and_blinks() -> None:
    orbit = LightOrbit(radius_m=1.5, speed_rad_s=1.0, phase_rad=0.3, visible_fraction=0.6)
    s = Scenario("o", (10.0, 10.0), (-4.0, -4.0, 0.0), (1.0, 2.0), orbit=orbit)
    pts = np.array([s.light_at(t)[:2] for t in np.arange(0.0, 6.3, 0.1)])
    np.testing.assert_allclose(np.hypot(*(pts - [1.0, 2.0]).T), 1.5)
    np.testing.assert_allclose(s.light_at(0.0)[:2], [1.0 + 1.5 * math.cos(0.3), 2.0 + 1.5 * math.sin(0.3)])
    lit = [s.light_on(t + 0.5) for t in range(200)]
    assert abs(np.mean(lit) - 0.6) < 0.05 and all(
        s.light_on(k + 0.1) == s.light_on(k + 0.9) for k in range(20)
    )
    wobbly = Scenario("w", (10.0, 10.0), (-4.0, -4.0, 0.0), (1.0, 2.0), orbit=LightOrbit(1.0, jitter_m=0.2))
    r = [math.dist(wobbly.light_at(t)[:2], (1.0, 2.0)) for t in np.arange(0, 20, 0.05)]
    assert 0.8 <= min(r) < 0.9 and 1.1 < max(r) <= 1.2
    assert (
        s.hidden_goal
        and not Scenario("x", (6.0, 6.0), (0.0, 0.0, 0.0), (1.0, 1.0), light=(1, 1, 0.6)).hidden_goal
    )


def test_default_suite_has_both_groups_and_is_deterministic() -> None:
    suite = default_suite(0)
    assert suite == default_suite(0) and suite != default_suite(1)
    static = [s for s in suite if s.group == "static_light"]
    hidden = [s for s in suite if s.group == "hidden_goal"]
    assert len(static) == 12 and len(hidden) >= 24
    for s in static:
        assert abs(math.dist(s.light[:2], s.goal) - LIGHT_OFFSET) < 1e-3 and s.goal_radius > LIGHT_OFFSET
    assert {s.orbit.radius_m for s in hidden} == {0.75, 1.5}
    assert all(s.goal_radius == HIDDEN_GOAL_RADIUS and s.light is None for s in hidden)
    sizes = {s.room_size for s in hidden}
    assert (6.0, 6.0) in sizes and (12.0, 9.0) in sizes and (10.0, 10.0) in sizes
    assert sum(bool(s.obstacles) for s in hidden) >= 6 and sum(not s.novel for s in hidden) >= 8
    assert sum(bool(s.pushes) for s in suite) >= len(suite) // 3
    # the push and the orbit's radius are crossed in the hidden group: every pairing is there, none rules
    cells = Counter((s.orbit.radius_m, bool(s.pushes)) for s in hidden)
    assert set(cells) == {(0.75, False), (0.75, True), (1.5, False), (1.5, True)}
    assert min(cells.values()) >= len(hidden) // 6
    assert any(s.orbit.jitter_m > 0 for s in hidden) and any(s.orbit.visible_fraction < 1 for s in hidden)
    doc = {"format_version": 1, "scenarios": [s.to_dict() for s in suite]}
    schemas.validate("miracle.scenarios", doc, "default suite")


def test_file_round_trip(tmp_path: Path) -> None:
    suite = default_suite(3, n_static=3, n_hidden=3)
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"format_version": 1, "scenarios": [s.to_dict() for s in suite]}))
    assert load_scenarios(path) == suite


def test_defaults_of_a_lab_file(tmp_path: Path) -> None:
    path = tmp_path / "s.json"
    one = {"name": "a", "room_size": [6, 6], "start": [0, 0, 0], "light": [1, 1], "goal": [1, 1.1],
           "push": {"time_s": 1, "force": [10, 0], "duration_s": 0.1},
           "pushes": [{"time_s": 3, "force": [0, 10], "duration_s": 0.1}]}  # fmt: skip
    path.write_text(json.dumps({"format_version": 1, "scenarios": [one]}))
    (s,) = load_scenarios(path)
    assert s.light == (1.0, 1.0, 0.6) and s.goal_radius == 0.3 and s.room_size == (6.0, 6.0)
    assert s.group == "novel" and s.novel  # a lab's own scenarios are not DeFINE's layouts
    assert [p.time_s for p in s.pushes] == [1.0, 3.0]  # the single push of older files, and the list


BASE = {"name": "a", "room_size": [10, 10], "start": [0, 0, 0], "light": [1, 1, 0.6], "goal": [1, 1]}


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"start": [9, 0, 0]}, "start .* is not inside"),
        ({"goal": [0, -7]}, "goal .* is not inside"),
        ({"light": [0, 0, 9]}, "light"),
        ({"friction_scale": 10}, "miracle.scenarios"),
        ({"extra": 1}, "miracle.scenarios"),
        ({"light_orbit": {"radius_m": 1.0}}, "miracle.scenarios"),  # both lights
        ({"light": None}, "miracle.scenarios"),
        ({"goal": [4.5, 0], "light_orbit": {"radius_m": 1.0}, "light": None}, "leaves the room"),
    ],
)
def test_bad_scenarios_are_refused(tmp_path: Path, change: dict, match: str) -> None:
    one = {k: v for k, v in {**BASE, **change}.items() if v is not None}
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"format_version": 1, "scenarios": [one]}))
    with pytest.raises(ScenarioError, match=match):
        load_scenarios(path)


def test_duplicate_names_and_unreadable_files(tmp_path: Path) -> None:
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"format_version": 1, "scenarios": [BASE, BASE]}))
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
    scenarios = load_scenarios(path)
    assert scenarios[0].name == "lab-1" and scenarios[0].obstacles and scenarios[0].pushes
    assert any(s.hidden_goal for s in scenarios)
