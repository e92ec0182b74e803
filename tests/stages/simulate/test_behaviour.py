"""Simulated participants look human and improve with practice in training; the test block (wider fly circle,
no walls) is harder, with a spread of outcomes that covers the real DeFINE participant's."""

from __future__ import annotations

import json
import statistics

import numpy as np
import pytest

from stages.simulate import SimulateResult
from tests.stages.simulate.helpers import movement, results, sessions


@pytest.fixture(scope="module")
def trials(default_study: SimulateResult) -> list[dict[str, float]]:
    out = []
    for session in sessions(default_study.out):
        room = json.loads((session / "environmentSettings.json").read_text())["room_size"]
        for res in results(session):
            rows = movement(session, int(res["trial_num"]))
            x = np.array([float(r["pos_x"]) for r in rows])
            z = np.array([float(r["pos_z"]) for r in rows])
            t = np.array([float(r["time"]) for r in rows])
            speed = np.hypot(np.diff(x), np.diff(z)) / np.diff(t)
            out.append(
                {
                    "trial": int(res["trial_num"]),
                    "block": int(res["block_num"]),
                    "time": float(res["time"]),
                    "distance": float(res["distance"]),
                    "score": float(res["score"]),
                    "path": float(res["path_length"]),
                    "detour": float(res["path_length"])
                    / max(0.5, float(np.hypot(x[-1] - x[0], z[-1] - z[0]))),
                    "still": float(np.mean(speed < 0.05)),
                    "max_abs": float(max(np.abs(x).max(), np.abs(z).max())),
                    "half": room[0] / 2.0,
                    "top_speed": float(np.percentile(speed, 99)),
                }
            )
    return out


def _tier_means(trials: list[dict[str, float]], key: str) -> list[float]:
    return [statistics.fmean(t[key] for t in trials if (t["trial"] - 1) // 10 == tier) for tier in range(3)]


def _mean(trials: list[dict[str, float]], key: str, first: int, last: int) -> float:
    return statistics.fmean(t[key] for t in trials if first <= t["trial"] <= last)


def test_default_study_size(default_study: SimulateResult) -> None:
    assert default_study.sessions == 15 and default_study.trials == 15 * 30


@pytest.mark.parametrize("key", ["path", "detour", "distance", "time", "still"])
def test_practice_improves_training_trials(trials: list[dict[str, float]], key: str) -> None:
    first, last = _mean(trials, key, 1, 5), _mean(trials, key, 11, 15)
    assert last < 0.85 * first, (key, first, last)


def test_scores_rise_in_training(trials: list[dict[str, float]]) -> None:
    assert _mean(trials, "score", 1, 5) < _mean(trials, "score", 6, 10) < _mean(trials, "score", 11, 15)


def test_test_block_is_harder_and_its_spread_covers_the_real_participant(
    trials: list[dict[str, float]],
) -> None:
    """The sample's participant ends 0.2-0.4 m from the goal in training, 2.8-3.0 m in every test trial."""
    assert _mean(trials, "distance", 16, 30) > 2.0 * _mean(trials, "distance", 11, 15)
    people = [trials[i * 30 : (i + 1) * 30] for i in range(15)]
    train = [statistics.median(t["distance"] for t in p if t["block"] == 1) for p in people]
    test = [statistics.median(t["distance"] for t in p if t["block"] == 2) for p in people]
    # the worst: a slow learner who overjudges depth by 28 % and commits from 5.5 m away, 1.75 m off in an
    # 11 m room (larger rooms, longer sight lines, larger depth errors)
    assert min(train) < 0.3 and max(train) < 2.0 and statistics.median(train) < 0.6
    assert min(test) < 0.6 and max(test) > 2.9


def test_durations_like_defines(trials: list[dict[str, float]]) -> None:
    times = sorted(t["time"] for t in trials)
    median = times[len(times) // 2]
    assert 4.0 < median < 10.0
    assert sum(3.0 <= t <= 20.0 for t in times) / len(times) > 0.85
    assert all(t < 120.5 for t in times)
    assert _mean(trials, "time", 1, 3) > 1.5 * _mean(trials, "time", 13, 15)


def test_locomotion_limits_and_walls(trials: list[dict[str, float]]) -> None:
    assert max(t["top_speed"] for t in trials) < 2.6  # 2 m/s, plus frame-time rounding of 1 ms
    assert statistics.fmean(t["top_speed"] for t in trials) > 1.7
    # walls (body radius 0.3) in each participant's own room, 6-12 m wide; the test block has none
    assert all(t["max_abs"] <= t["half"] - 0.3 + 1e-4 for t in trials if t["block"] == 1)
    assert {t["half"] for t in trials} <= {v / 4 for v in range(12, 25)} and len(
        {t["half"] for t in trials}
    ) > 5
    assert max(t["max_abs"] - t["half"] for t in trials if t["block"] == 2) < 6.0  # some overshoot the goal


def test_individual_differences(trials: list[dict[str, float]], default_study: SimulateResult) -> None:
    per = [statistics.fmean(t["distance"] for t in trials[i * 30 : (i + 1) * 30]) for i in range(15)]
    assert max(per) > 1.5 * min(per)


def test_result_summary_matches_the_files(
    trials: list[dict[str, float]], default_study: SimulateResult
) -> None:
    thirds = default_study.thirds
    assert [(t.first_trial, t.last_trial, t.trials) for t in thirds] == [
        (1, 10, 150),
        (11, 20, 150),
        (21, 30, 150),
    ]
    for third, path, distance in zip(
        thirds, _tier_means(trials, "path"), _tier_means(trials, "distance"), strict=True
    ):
        assert third.path_length_m == pytest.approx(path, abs=1e-3)
        assert third.distance_m == pytest.approx(distance, abs=1e-3)
