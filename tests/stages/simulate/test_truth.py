"""The ground truth: its exact shape, consistent with DeFINE's distances, never inside the raw logs."""

from __future__ import annotations

import json
import math

from stages.simulate import TRUTH_FORMAT, SimulateResult
from tests.stages.simulate.helpers import goals, movement, results, sessions, truth


def test_shape_and_order(small_release: SimulateResult) -> None:
    doc = json.loads(small_release.truth_out.read_text())
    assert list(doc) == ["format", "trials"] and doc["format"] == TRUTH_FORMAT
    keys = [(t["experiment"], t["ppid"], t["session"], t["trial"]) for t in doc["trials"]]
    assert keys == sorted(keys) and len(set(keys)) == len(keys) == small_release.trials
    for item in doc["trials"]:
        assert set(item) == {"experiment", "ppid", "session", "trial", "goal", "strategy", "strategy_point"}
        assert len(item["goal"]) == 2 and all(isinstance(v, float) for v in item["goal"])
        assert item["strategy"] == "centre" and item["strategy_point"] == item["goal"]  # the default


def test_truth_matches_trial_results_distance(
    small_release: SimulateResult, small_legacy: SimulateResult
) -> None:
    for study in (small_release, small_legacy):
        known = truth(study.truth_out)
        for session in sessions(study.out):
            options = goals(session)
            for res in results(session):
                key = (res["experiment"], res["ppid"], 1, int(res["trial_num"]))
                goal = known[key]
                assert list(goal) in [list(map(float, g)) for g in options]
                last = movement(session, key[3])[-1]
                x, z = float(last["pos_x"]), float(last["pos_z"])
                to_goal = math.dist((x, z), goal)
                nearest = min(math.dist((x, z), g) for g in options)
                # the end frame still moves (at most 2 m/s for one frame) before DeFINE measures
                expected = to_goal if res["block_num"] == "2" else nearest
                assert abs(float(res["distance"]) - expected) < 0.12, (key, res["distance"], expected)


def test_truth_never_in_raw(small_release: SimulateResult) -> None:
    assert not small_release.truth_out.is_relative_to(small_release.out)
    files = [p for p in small_release.out.rglob("*") if p.is_file()]
    for path in files:
        assert b"ground_truth" not in path.read_bytes(), path
        if path.suffix == ".csv" or path.name.startswith("."):  # settings say "one_active_goal_in_test"
            assert b"goal" not in path.read_bytes(), path
