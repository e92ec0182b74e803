"""DeFINE's locomotion, input axes and score formulas, against hand-computed values and the real sample."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from stages.common.define.format import format_double
from stages.common.define.scoring import final_distance, legacy_score, release_score
from stages.simulate.motion import Body, FrameClock, Locomotion, step_axis, step_body
from stages.simulate.settings import SCORE_METHODS
from tests.stages.simulate.helpers import SAMPLE_SESSION

LOCO = Locomotion()


def test_axis_ramps_snaps_and_falls_back() -> None:
    axis = 0.0
    for _ in range(10):
        axis = step_axis(axis, 1, 1 / 30, 3.0, 3.0)
    assert axis == pytest.approx(1.0)
    assert step_axis(0.5, -1, 0.01, 3.0, 3.0) == pytest.approx(-0.03)  # snap to 0, then move
    assert step_axis(0.5, 0, 0.1, 3.0, 3.0) == pytest.approx(0.2)
    assert step_axis(0.1, 0, 0.1, 3.0, 3.0) == 0.0


def test_walking_speed_rotation_and_coasting() -> None:
    body = Body(0.0, -4.0, 90.0)
    dt = 1 / 100
    for _ in range(200):
        step_body(body, 1, 0, dt, loco=LOCO, wall_half=None)
    moved = step_body(body, 1, 0, dt, loco=LOCO, wall_half=None)
    assert moved / dt == pytest.approx(2.0)  # max_forward_speed
    assert body.z == pytest.approx(-4.0) and body.x > 3.5
    x_before = body.x
    for _ in range(100):
        step_body(body, 0, 0, dt, loco=LOCO, wall_half=None)
    assert body.x - x_before == pytest.approx(0.555, abs=0.02)  # the axis runs down: ~0.56 m of coasting
    turner = Body(0.0, 0.0, 0.0)
    for _ in range(200):
        step_body(turner, 0, 1, dt, loco=LOCO, wall_half=None)
    yaw = turner.yaw
    step_body(turner, 0, 1, dt, loco=LOCO, wall_half=None)
    assert (turner.yaw - yaw) / dt == pytest.approx(85.0)


def test_walls_stop_the_body_and_it_slides() -> None:
    body = Body(4.5, 0.0, 45.0, axis_v=1.0)
    for _ in range(100):
        step_body(body, 1, 0, 0.01, loco=LOCO, wall_half=5.0)
    assert body.x == pytest.approx(4.7) and body.z > 1.0


def test_frame_clock_rates(rng: np.random.Generator) -> None:
    clock = FrameClock(1 / 90, jitter=0.05, drop_prob=0.02)
    dt = clock.intervals(20_000, rng)
    assert (dt > 0).all() and 1 / 95 < np.median(dt) < 1 / 85
    assert 0.01 < np.mean(dt > 1.5 / 90) < 0.04


def test_legacy_score_reproduces_the_sample(define_sample: Path) -> None:
    scenario = {"time_coeff": 0.01, "distance_coeff": 0.2}
    with (define_sample / SAMPLE_SESSION / "trial_results.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    # trial 6's float time is exact in print; the others print a rounded float
    row = rows[5]
    assert format_double(legacy_score(float(row["time"]), float(row["distance"]), scenario)) == row["score"]
    for row in rows:
        ours = legacy_score(float(row["time"]), float(row["distance"]), scenario)
        assert ours == pytest.approx(float(row["score"]), rel=1e-7)


def test_release_score_formula_and_clip() -> None:
    accuracy = SCORE_METHODS["Method 2"]
    expected = (0.5 * np.exp(-0.2 * 5.0) + 3.4 * np.exp(-1.0 * 0.3)) * 300
    assert release_score(5.0, 0.3, accuracy) == pytest.approx(expected, rel=1e-6)
    assert release_score(60.0, 3.0, SCORE_METHODS["Method 1"]) == 0.0  # clipped
    assert release_score(4.0, 0.2, SCORE_METHODS["Method 1"]) > 0.0


def test_final_distance_rules() -> None:
    goals = ((3.0, -4.0), (-4.0, 3.0))
    assert final_distance(2.0, -4.0, goals, None) == pytest.approx(1.0)
    assert final_distance(2.0, -4.0, goals, 1) == pytest.approx(np.hypot(6.0, 7.0), rel=1e-6)
    assert final_distance(2.9, -4.0, goals, 0, deadzone=0.3) == 0.0
