"""Path distances (DTW, discrete Frechet) and the scenarios rebuilt from held-out human trials."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from stages.common.io.dataset import EpisodeInfo
from stages.common.io.hashing import sha256_file
from stages.validate_go1.errors import ScenarioError
from stages.validate_go1.humans import human_trials, person_order
from stages.validate_go1.likeness import (
    dtw,
    frechet,
    frechet_pair,
    likeness_summary,
    path_distances,
    resample,
)
from stages.validate_go1.report import bootstrap_ci
from tests.stages.handoff.tiny_dataset import PARTICIPANTS, make_dataset


def test_resampling_is_by_arc_length() -> None:
    slow = np.array([[0.0, 0.0], [0.01, 0.0], [0.02, 0.0], [1.0, 0.0]])
    pts = resample(slow, 0.25)
    np.testing.assert_allclose(pts[:, 0], [0.0, 0.25, 0.5, 0.75, 1.0])
    assert len(resample(np.zeros((5, 2)))) == 1


def test_distances_of_known_paths() -> None:
    a = np.stack([np.linspace(0, 4, 41), np.zeros(41)], axis=1)
    assert dtw(a, a) == 0.0 and frechet(a, a) == 0.0
    b = a + np.array([0.0, 0.5])  # the same line 0.5 m to the side
    assert dtw(a, b) == pytest.approx(0.5) and frechet(a, b) == pytest.approx(0.5)
    detour = np.array([[0.0, 0.0], [0.0, 2.0], [4.0, 2.0], [4.0, 0.0]])  # out and back, 2 m off at most
    near, far = path_distances(b, a), path_distances(detour, a)
    assert near["frechet_m"] == pytest.approx(0.5, abs=1e-6) and far["frechet_m"] == pytest.approx(
        2.0, abs=1e-6
    )
    assert 0 < near["dtw_m"] < far["dtw_m"]
    # time does not matter: the same path walked at another speed is at distance 0
    assert path_distances(np.repeat(a, 3, axis=0), a)["dtw_m"] == pytest.approx(0.0, abs=1e-9)


def _line(x0: float, x1: float, y: float = 0.0) -> np.ndarray:
    return np.stack([np.linspace(x0, x1, 11), np.full(11, y)], axis=1)


def test_where_the_frechet_distance_is_attained() -> None:
    person = _line(0.0, 5.0)  # the person walks on past the goal at x = 3
    stopped = _line(0.0, 3.0)  # the robot stops there, on the person's line
    value, i, j = frechet_pair(resample(stopped), resample(person))
    assert value == frechet(resample(stopped), resample(person)) == pytest.approx(2.0)
    assert (i, j) == (len(resample(stopped)) - 1, len(resample(person)) - 1)  # the two last points
    end = path_distances(stopped, person)
    assert end["frechet_at_end"] and end["frechet_where"] == 1.0 and end["end_gap_m"] == pytest.approx(2.0)
    # a spike 1.5 m off the line halfway, then on to the person's end: the leash is longest in the middle
    bump = np.array([[0.0, 0.0], [2.5, 0.0], [2.5, 1.5], [2.5, 0.0], [5.0, 0.0]])
    mid = path_distances(bump, person)
    assert mid["frechet_m"] == pytest.approx(1.5, abs=1e-6) and not mid["frechet_at_end"]
    assert mid["frechet_where"] == 0.5 and mid["end_gap_m"] == 0.0
    # the same distances as before, the new figures beside them
    assert {k: mid[k] for k in ("dtw_m", "frechet_m")} == {
        "dtw_m": round(dtw(resample(bump), resample(person)), 4),
        "frechet_m": round(frechet(resample(bump), resample(person)), 4),
    }
    # the last 10% of the person's arc length counts as the end: 4.6 of 5 m is, 4.4 is not
    assert path_distances(_line(0.0, 0.4), person)["frechet_where"] == 1.0  # stopped at 0.4: the end pair
    near = path_distances(np.array([[0.0, 0.0], [4.6, 0.0], [4.6, 1.2], [4.6, 0.0], [5.0, 0.0]]), person)
    far = path_distances(np.array([[0.0, 0.0], [4.4, 0.0], [4.4, 1.2], [4.4, 0.0], [5.0, 0.0]]), person)
    assert near["frechet_where"] == pytest.approx(0.92) and near["frechet_at_end"]
    assert far["frechet_where"] == pytest.approx(0.88) and not far["frechet_at_end"]
    # a person who did not move: everything is at their end
    still = path_distances(stopped, np.zeros((3, 2)))
    assert still["frechet_where"] == 1.0 and still["frechet_at_end"] and still["end_gap_m"] == 3.0


def test_human_trials_rebuild_the_held_out_persons_test_trial(tmp_path: Path) -> None:
    dataset = make_dataset(tmp_path / "dataset")
    (trial,) = human_trials(dataset, 5)  # two people: fold 0 holds one, with one test trial
    s = trial.scenario
    assert trial.episode_id.startswith(sorted(PARTICIPANTS)[0]) and s.group == "human" and not s.novel
    assert s.goal == (2.0, 3.0) and s.goal_radius == 0.5 and s.hidden_goal
    assert s.orbit.radius_m == pytest.approx(1.0, abs=1e-3) and s.orbit.speed_rad_s == pytest.approx(
        1.0, abs=1e-3
    )
    assert math.dist(s.light_at(0.0)[:2], (3.0, 3.0)) < 1e-3  # the fly started at angle 0
    assert s.start[:2] == trial.path[0] == (0.0, -4.0) and trial.path[-1][1] == pytest.approx(3.0, abs=0.05)
    # the other person walked the same layout, start and goal: their path is the trial's peer
    assert trial.layout and trial.person == 0 and trial.peer is not None and trial.peer != trial.path
    assert trial.peer[0] == (0.0, -4.0) and trial.peer[-1][1] == pytest.approx(3.0, abs=0.05)
    people = trial.record()["people"]
    assert people == path_distances(np.asarray(trial.peer), np.asarray(trial.path)) and people["dtw_m"] > 0.1
    assert trial.record()["held_out"].startswith("fold 0 of 2")
    # a policy trained on another dataset never saw anyone here: every person's test trial is used
    both = human_trials(dataset, 5, {"dataset_manifest_sha256": "0" * 64})
    assert [t.person for t in both] == [0, 1] and both[0].record()["held_out"].startswith("all")
    assert human_trials(dataset, 5, {"dataset_manifest_sha256": sha256_file(dataset / "manifest.json")}) == [
        trial
    ]
    # a policy that lists whom it never trained on: exactly those people, here the second one
    sha = sha256_file(dataset / "manifest.json")
    second = sorted(PARTICIPANTS)[1]
    (named,) = human_trials(dataset, 5, {"dataset_manifest_sha256": sha, "held_out_participants": [second]})
    assert named.episode_id.startswith(second) and "never trained on" in named.record()["held_out"]
    assert human_trials(dataset, 5, {"dataset_manifest_sha256": sha, "held_out_participants": []}) == []
    assert human_trials(dataset, 0) == []
    with pytest.raises(ScenarioError, match="cannot read human trials"):
        human_trials(tmp_path / "nothing", 3)


def _record(person: int, layout: str, people: dict | None, **dtw: float) -> dict:
    return {
        "human": {"person": person, "layout": layout, "people": people, "held_out": "fold 0 of 5"},
        "likeness": {c: {"dtw_m": d, "frechet_m": 2 * d} for c, d in dtw.items()},
    }


def test_likeness_summary_gives_the_ceiling_and_paired_differences() -> None:
    records = [
        _record(0, "A", {"dtw_m": 0.2, "frechet_m": 0.5}, policy=0.5, circle_fit=0.7, chase=0.4),
        _record(1, "A", {"dtw_m": 0.4, "frechet_m": 0.9}, policy=0.6, circle_fit=0.9, chase=0.5),
        _record(1, "B", None, policy=1.0, circle_fit=1.1, chase=1.3),
        {"name": "no human trial"},
    ]
    out = likeness_summary(records, ["policy", "chase", "circle_fit"], bootstrap_ci)
    like, people, paired = out["likeness"], out["likeness_people"], out["likeness_paired"]
    assert like["policy"]["episodes"] == 3 and like["policy"]["dtw_m"] == pytest.approx(0.7)
    assert like["circle_fit"]["frechet_m"] == pytest.approx(2 * 0.9)
    assert people["trials"] == 3 and people["participants"] == 2 and people["layouts"] == 2
    assert people["with_peer"] == 2 and people["people"]["dtw_m"] == pytest.approx(0.3)
    assert people["held_out"] == "fold 0 of 5"
    # the policy minus each rule on the same trials: closer than circle_fit on all three, not than chase
    cf = paired["circle_fit"]
    assert cf["trials"] == 3 and cf["dtw_difference_m"] == pytest.approx(-0.2) and cf["dtw_ci95"][1] < 0
    assert paired["chase"]["dtw_difference_m"] == pytest.approx((0.1 + 0.1 - 0.3) / 3, abs=1e-4)  # rounded
    assert paired["chase"]["dtw_ci95"][0] < 0 < paired["chase"]["dtw_ci95"][1]
    # and minus the people's own spread where a peer exists: how far from the ceiling
    assert paired["people"]["trials"] == 2 and paired["people"]["dtw_difference_m"] == pytest.approx(0.25)
    assert likeness_summary(records[3:], ["policy"], bootstrap_ci) == {}


def test_likeness_summary_counts_the_ends_where_the_trials_have_them() -> None:
    records = [_record(k % 2, "AB"[k % 2], None, policy=0.5, circle_fit=0.6) for k in range(4)]
    old = likeness_summary(records, ["policy", "circle_fit"], bootstrap_ci)
    for k, r in enumerate(records):  # the policy's Frechet at the end in 3 of 4 trials, circle_fit's in 1
        r["likeness"]["policy"].update(frechet_at_end=k < 3, frechet_where=0.95, end_gap_m=1.0 + k)
        r["likeness"]["circle_fit"].update(frechet_at_end=k == 0, frechet_where=0.5, end_gap_m=0.5)
    out = likeness_summary(records, ["policy", "circle_fit"], bootstrap_ci)
    pol, cf = out["likeness"]["policy"], out["likeness"]["circle_fit"]
    assert pol["frechet_at_end"] == 3 and pol["frechet_at_end_share"] == 0.75 and pol["end_gap_m"] == 2.5
    assert pol["end_gap_ci95"][0] < 2.5 < pol["end_gap_ci95"][1]
    assert cf["frechet_at_end"] == 1 and cf["frechet_at_end_share"] == 0.25
    assert cf["end_gap_m"] == 0.5 and cf["end_gap_ci95"] == [0.5, 0.5]
    # the existing figures are unchanged; records from before the new fields give none of them
    for c in ("policy", "circle_fit"):
        assert {k: v for k, v in out["likeness"][c].items() if k in old["likeness"][c]} == old["likeness"][c]
        assert "frechet_at_end" not in old["likeness"][c] and "end_gap_m" not in old["likeness"][c]
    assert out["likeness_paired"] == old["likeness_paired"]
    del records[0]["likeness"]["policy"]["frechet_at_end"]  # one trial without them: not counted at all
    assert "frechet_at_end" not in likeness_summary(records, ["policy"], bootstrap_ci)["likeness"]["policy"]


def _reference(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """DTW (mean matched distance on the best alignment, ties: diagonal, then a, then b) and discrete
    Frechet by the textbook cell-by-cell recurrences."""
    n, m, inf = len(a), len(b), float("inf")
    total = [[inf] * (m + 1) for _ in range(n + 1)]
    pairs = [[0] * (m + 1) for _ in range(n + 1)]
    leash = [[inf] * (m + 1) for _ in range(n + 1)]
    total[0][0] = leash[0][0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            cost = math.dist(a[i - 1], b[j - 1])
            options = [(total[i - 1][j - 1], pairs[i - 1][j - 1]), (total[i - 1][j], pairs[i - 1][j]),
                       (total[i][j - 1], pairs[i][j - 1])]  # fmt: skip
            best = min(options, key=lambda o: o[0])  # min keeps the first of equals: the tie order
            total[i][j], pairs[i][j] = cost + best[0], best[1] + 1
            leash[i][j] = max(cost, min(leash[i - 1][j], leash[i][j - 1], leash[i - 1][j - 1]))
    return total[n][m] / pairs[n][m], leash[n][m]


def test_dtw_and_frechet_equal_the_cell_by_cell_recurrences() -> None:
    rng = np.random.default_rng(11)
    for n, m in ((1, 1), (1, 7), (9, 2), (23, 31), (40, 17)):
        a, b = rng.normal(size=(n, 2)), rng.normal(size=(m, 2))
        a[: n // 3] = np.round(a[: n // 3])  # some repeated points: ties between predecessors
        b[: m // 3] = np.round(b[: m // 3])
        want_dtw, want_frechet = _reference(a, b)
        assert dtw(a, b) == pytest.approx(want_dtw, rel=1e-12) and frechet(a, b) == want_frechet
        value, i, j = frechet_pair(a, b)  # the same value, attained at a pair of points
        assert value == want_frechet and math.dist(a[i], b[j]) == pytest.approx(value, rel=1e-12)


def test_the_report_shows_the_ceiling_the_paired_differences_and_the_camera() -> None:
    from stages.validate_go1.model import RobotModel  # noqa: PLC0415
    from stages.validate_go1.report import build_summary  # noqa: PLC0415
    from stages.validate_go1.report_html import report_html  # noqa: PLC0415
    from tests.stages.validate_go1.test_report import _record as report_record  # noqa: PLC0415

    records = []
    for k, (policy_dtw, chase_dtw) in enumerate(((0.5, 0.8), (0.6, 0.7), (0.9, 1.0))):
        r = report_record(
            f"human{k:02d}", "human", True, {"policy": ("success", 0.8), "chase": ("timeout", 0.0)}
        )
        r.update(
            _record(k % 2, "AB"[k % 2], {"dtw_m": 0.3, "frechet_m": 0.6}, policy=policy_dtw, chase=chase_dtw)
        )
        cam = {"readings": 100, "ms_per_reading": 12.0, "both": 40, "camera_only": 1, "geometric_only": 3,
               "neither": 56, "detection_agreement": 0.96, "bearing_abs_err_deg": 0.3,
               "range_abs_err_m": 0.01}  # fmt: skip
        r["camera"] = {"policy": cam, "chase": cam}
        records.append(r)

    class _Policy:
        feature_kind = "sightings"

    robot = RobotModel("builtin", None, "built-in Go1")
    s = build_summary(records, _Policy(), "a" * 64, robot, {"seed": 0})  # type: ignore[arg-type]
    assert s["likeness_paired"]["chase"]["dtw_difference_m"] == pytest.approx(-0.5 / 3, abs=1e-4)
    assert s["likeness_people"]["people"]["dtw_m"] == pytest.approx(0.3)
    assert s["camera"]["readings"] == 600 and s["camera"]["detection_agreement"] == pytest.approx(0.96)
    page = report_html(s, recorded=False)
    assert (
        "3 trials of 2 people, 2 layouts" in page and "the ceiling" in page and "policy minus chase" in page
    )
    assert "600 readings: 12.0 ms each" in page and "None" not in page
    assert "Frechet attained at the end" in page  # '-': these trials have no end figures
    records[0]["likeness"]["policy"].update(frechet_at_end=True, frechet_where=1.0, end_gap_m=2.0)
    records[1]["likeness"]["policy"].update(frechet_at_end=False, frechet_where=0.4, end_gap_m=1.0)
    records[2]["likeness"]["policy"].update(frechet_at_end=True, frechet_where=0.95, end_gap_m=3.0)
    s = build_summary(records, _Policy(), "a" * 64, robot, {"seed": 0})  # type: ignore[arg-type]
    assert "<td>2 of 3 (67%)</td><td>2.00 (" in report_html(s, recorded=False)


def test_people_are_ordered_by_their_trials_not_their_pseudonyms() -> None:
    def infos(names: tuple[str, str, str]) -> list[EpisodeInfo]:
        trials = {names[0]: (3, 900, 9.0), names[1]: (3, 500, 5.0), names[2]: (4, 500, 5.0)}
        return [
            EpisodeInfo(f"e/{p}_S001_T{t:03d}.mcap", "0" * 64, p, 1, t, 1, "test", 1, rows, dur)
            for p, (t, rows, dur) in trials.items()
        ]

    first, other = ("p-aaa", "p-bbb", "p-ccc"), ("p-zzz", "p-yyy", "p-xxx")  # the same people, another key
    a, b = person_order(infos(first)), person_order(infos(other))
    assert [a[p] for p in first] == [b[p] for p in other] == [1, 0, 2]  # the second's trial 3 was shorter
