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


def _record(name: str, group: str, hidden: bool, outcomes: dict[str, tuple[str, float]]) -> dict:
    scenario = {"name": name, "room_size": [8.0, 6.0], "start": [-3.0, -2.0, 0.0], "goal": [2.0, 1.0],
                "group": group, "obstacles": [{"center": [0.0, 0.0], "half_size": [0.1, 1.0]}]}  # fmt: skip
    if hidden:
        scenario["light_orbit"] = {"radius_m": 0.75}
        scenario["goal_radius"] = 0.5
    else:
        scenario["light"] = [2.0, 1.15, 0.6]
    results = {}
    for c, (outcome, spl) in outcomes.items():
        ep = _ep(outcome, spl, 10.0 if outcome == "success" else None, 20.0, 1.0)
        results[c] = {**ep, "scenario": name, "controller": c, "final_distance_m": 0.1, "shortest_m": 5.0,
                      "plans": 1, "search_fraction": 0.1, "plan_fraction": 0.8}  # fmt: skip
    paths = {c: [[-3.0, -2.0], [0.0, 0.5], [2.0, 1.0]] for c in outcomes}
    return {
        "name": name,
        "scenario": scenario,
        "results": results,
        "paths": paths,
        "plans": [[[-3, -2], [2, 1]]],
    }


def test_the_headline_is_the_hidden_goal_group_with_paired_differences(tmp_path) -> None:
    from stages.validate_go1.model import RobotModel  # noqa: PLC0415
    from stages.validate_go1.plots import plot_paths  # noqa: PLC0415
    from stages.validate_go1.report import _no_paths, build_summary  # noqa: PLC0415
    from stages.validate_go1.report_html import report_html  # noqa: PLC0415

    records = [
        _record("s00", "static_light", False, {"policy": ("success", 0.9), "chase": ("success", 0.9)}),
        _record("h00", "hidden_goal", True, {"policy": ("success", 0.8), "chase": ("timeout", 0.0)}),
        _record("h01", "hidden_goal", True, {"policy": ("timeout", 0.0), "chase": ("timeout", 0.0)}),
    ]
    robot = RobotModel("builtin", None, "built-in Go1 (no Menagerie model under /home/someone/menagerie)")

    class _Policy:
        feature_kind = "relative"

    s = build_summary(records, _Policy(), "a" * 64, robot, {"seed": 0})  # type: ignore[arg-type]
    head = s["headline"]
    assert head["policy"]["episodes"] == 2 and head["policy"]["success_rate"] == 0.5  # s00 left out
    assert head["comparisons"]["chase"]["success_difference"] == 0.5
    assert head["comparisons"]["chase"]["spl_difference"] == pytest.approx(0.4)
    assert s["comparisons"]["static_light"]["chase"]["spl_difference"] == 0.0
    assert s["groups"]["hidden_goal"]["spl_ci95"][0] <= 0.4 <= s["groups"]["hidden_goal"]["spl_ci95"][1]
    assert "/home" not in s["model"]["note"] and _no_paths("at /a/b/c.xml") == "at c.xml"
    page = report_html(s, recorded=False)
    assert "None" not in page and "/home" not in page and "paths_hidden_goal.png" in page
    assert "Headline: the hidden-goal scenarios (2)" in page and "+0.50" in page
    plot_paths(tmp_path / "p.png", records, "group hidden_goal")
    assert (tmp_path / "p.png").read_bytes()[:4] == b"\x89PNG"


def test_a_human_trial_that_ran_only_some_baselines_is_summarised_over_those_it_ran() -> None:
    from stages.validate_go1.model import RobotModel  # noqa: PLC0415
    from stages.validate_go1.report import build_summary  # noqa: PLC0415
    from stages.validate_go1.report_html import report_html  # noqa: PLC0415

    both = {"policy": ("success", 0.8), "chase": ("timeout", 0.0), "oracle": ("success", 1.0)}
    records = [
        _record("h00", "hidden_goal", True, both),
        _record("p00", "human", False, {"policy": ("timeout", 0.0), "chase": ("success", 0.5)}),  # no oracle
    ]

    class _Policy:
        feature_kind = "relative"

    s = build_summary(records, _Policy(), "a" * 64, RobotModel("builtin", None, "built-in"), {"seed": 0})  # type: ignore[arg-type]
    assert s["baselines"]["oracle"]["episodes"] == 1 and s["baselines"]["chase"]["episodes"] == 2
    assert set(s["comparisons"]["human"]) == {"chase"} and "human" not in s["baselines_by_group"]["oracle"]
    assert s["comparisons"]["human"]["chase"]["success_difference"] == -1.0
    assert s["headline"]["comparisons"]["oracle"]["success_difference"] == 0.0  # the hidden trial has all
    assert s["scenarios"][1]["baselines"].keys() == {"chase"}
    assert "not run" in report_html(s, recorded=False)


def test_an_interval_with_signed_bounds_reads_plainly() -> None:
    from stages.validate_go1.report_html import fmt  # noqa: PLC0415

    assert fmt([-0.3512, -0.0149]) == "-0.35 to -0.01"  # not "-0.35--0.01"
    assert fmt([0.58, 1.0]) == "0.58 to 1.00" and fmt(None) == "-" and fmt(3) == "3"


@pytest.mark.parametrize(
    "rooms", [[(8.0, 8.0), (10.0, 10.0), (12.0, 9.0)], [(10.0, 10.0)] * 2, [(8.0, 6.0)] * 5]
)
def test_no_panel_title_runs_into_the_legend(rooms: list[tuple[float, float]]) -> None:
    import matplotlib.pyplot as plt  # noqa: PLC0415

    from stages.validate_go1.plots import paths_figure  # noqa: PLC0415

    three = {"policy": ("success", 0.8), "policy+approach": ("success", 0.8), "circle_fit": ("timeout", 0.0)}
    records = []
    for k, size in enumerate(rooms):  # a row of square rooms: their titles ran into the legend's 2nd row
        r = _record(f"h{k:02d}", "new_pocket", True, three)
        r["scenario"]["room_size"] = list(size)
        records.append(r)
    fig = paths_figure(records, f"group new_pocket: {len(records)} scenarios")
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    legend = fig.legends[0].get_window_extent(renderer)
    titles = [ax.title.get_window_extent(renderer) for ax in fig.axes if ax.get_title()]
    plt.close(fig)
    assert len(titles) == len(rooms)
    assert all(t.y1 <= legend.y0 for t in titles), (legend, titles)
