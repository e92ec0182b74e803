"""Aggregates of the report."""

from __future__ import annotations

import pytest

from stages.validate_go1.report import aggregate, bootstrap_ci


def _ep(outcome: str, spl: float, t: float | None, sim: float, wall: float, contacts: int = 0) -> dict:
    return {
        "outcome": outcome, "spl": spl, "time_to_goal_s": t, "sim_time_s": sim, "wall_time_s": wall,
        "wall_contacts": contacts, "path_length_m": 5.0, "approach_fraction": 0.5,
    }  # fmt: skip


def test_aggregate_counts_and_means() -> None:
    agg = aggregate(
        [_ep("success", 0.9, 10.0, 10.0, 0.5), _ep("success", 0.7, 20.0, 20.0, 0.5, 2),
         _ep("fall", 0.0, None, 3.0, 0.1), _ep("timeout", 0.0, None, 60.0, 1.9, 1)]
    )  # fmt: skip
    assert agg["episodes"] == 4 and agg["successes"] == 2 and agg["success_rate"] == 0.5
    assert agg["spl"] == pytest.approx(0.4)
    assert agg["time_to_goal_s"] == pytest.approx(15.0)  # successes only
    assert agg["falls"] == 1 and agg["timeouts"] == 1 and agg["wall_contacts"] == 3
    assert agg["real_time_factor"] == pytest.approx(93.0 / 3.0)  # total sim / total wall


def test_aggregate_of_nothing_and_of_failures() -> None:
    assert aggregate([])["episodes"] == 0
    agg = aggregate([_ep("timeout", 0.0, None, 60.0, 2.0)])
    assert agg["success_rate"] == 0.0 and agg["time_to_goal_s"] is None


def test_bootstrap_interval_brackets_the_rate_and_narrows_with_more_scenarios() -> None:
    few = bootstrap_ci([1.0, 0.0, 1.0, 1.0])
    many = bootstrap_ci([1.0, 0.0, 1.0, 1.0] * 25)
    assert few[0] <= 0.75 <= few[1] and many[0] <= 0.75 <= many[1]
    assert many[1] - many[0] < few[1] - few[0]
    assert bootstrap_ci([1.0] * 10) == [1.0, 1.0] and bootstrap_ci([]) == [0.0, 0.0]
    assert bootstrap_ci([0.0, 1.0] * 5) == bootstrap_ci([0.0, 1.0] * 5)  # seeded
