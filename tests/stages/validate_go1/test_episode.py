"""Episodes end on success (stopped in the goal), fall or timeout, with honest metrics from the trace."""

from __future__ import annotations

import numpy as np

from stages.validate_go1.baselines import RandomWalk, make_controller
from stages.validate_go1.episode import Outcome, Trace, run_episode, score
from stages.validate_go1.gait import GaitController
from stages.validate_go1.mapping import RangeScanner
from stages.validate_go1.navigator import Mode, Navigator
from stages.validate_go1.occupancy import Occupancy
from stages.validate_go1.scenarios import LightOrbit, Push
from stages.validate_go1.sensing import LightSensor
from tests.stages.validate_go1.conftest import LinePlanner, scenario


def _run(make_scene, s, controller, name="running_mean", timeout=30.0, seed=0):
    scene, data = make_scene(s)
    rng = np.random.default_rng(seed)
    trace = run_episode(
        scene,
        data,
        s,
        controller,
        gait=GaitController(),
        sensor=LightSensor(scene, rng),
        timeout_s=timeout,
        scanner=RangeScanner(scene, np.random.default_rng([seed, 1])),
    )
    return score(trace, s, name, len(controller.plans)), trace


def _nav(s, rule="running_mean"):
    return Navigator(Occupancy(s.room_size), s.start[:2], rule)  # walls and boxes: from its scans


def test_walking_to_the_light_reaches_the_goal_and_stops(make_scene) -> None:
    s = scenario(start=(-1.0, 0.0, 2.0), goal=(1.5, 0.5))
    result, trace = _run(make_scene, s, _nav(s))
    assert result.outcome == "success" and result.success
    assert result.final_distance_m < s.goal_radius
    assert 0.8 < result.spl <= 1.0 and result.shortest_m < result.path_length_m
    assert result.time_to_goal_s is not None and result.time_to_goal_s <= result.sim_time_s - 1.0 + 1e-9
    assert result.wall_contacts == 0 and result.approach_fraction > 0.9
    assert trace.pose[0][1:3] == (-1.0, 0.0) and trace.commands[-1][4] == Mode.ARRIVED.value
    assert len(trace.body[0][1]) == 4 + 12 * 3 and result.real_time_factor > 1.0


def test_walking_through_the_goal_is_not_a_success(make_scene) -> None:
    s = scenario(start=(-2.0, 0.0, 0.0), goal=(0.0, 0.0), light=(2.5, 0.0, 0.6), goal_radius=0.5)
    result, trace = _run(make_scene, s, _nav(s), timeout=20.0)  # to the light 2.5 m past the goal
    assert result.outcome == "timeout" and result.final_distance_m > 2.0
    assert any(abs(x) < 0.3 and abs(y) < 0.3 for _, x, y, _, _ in trace.pose)  # it did walk through


def test_the_hidden_goal_is_found_from_the_circling_light(make_scene) -> None:
    s = scenario(
        start=(-3.0, -1.0, 0.0), goal=(1.5, 1.0), orbit=LightOrbit(1.0, phase_rad=0.5), goal_radius=0.5
    )
    fit, _ = _run(make_scene, s, _nav(s, "circle_fit"), "circle_fit", timeout=40.0)
    chase, _ = _run(make_scene, s, _nav(s, "chase"), "chase", timeout=40.0)
    assert fit.outcome == "success" and fit.final_distance_m < 0.3
    assert chase.outcome == "timeout"  # chasing a light faster than the robot never stops inside


def test_the_hybrid_navigator_walks_the_plan_then_approaches(make_scene) -> None:
    s = scenario(start=(-2.0, -1.0, 0.0), goal=(1.0, 1.0), friction_scale=0.8, trunk_mass_delta=1.5)
    planner = LinePlanner()
    nav = Navigator(Occupancy(s.room_size), s.start[:2], "policy+approach", planner=planner)
    result, trace = _run(make_scene, s, nav, name="policy+approach")
    assert result.outcome == "success"
    assert result.plans >= 1 and len(trace.plan_times) == result.plans
    assert result.approach_fraction < 0.5  # most of the way on the plan's waypoints
    assert {row[4] for row in trace.commands} >= {"follow", "arrived"}


def test_pushes_do_not_topple_it_but_a_shove_does(make_scene) -> None:
    pushes = (Push(1.0, (0.0, 50.0), 0.1), Push(3.0, (-40.0, 0.0), 0.1))
    s = scenario(start=(-1.0, 0.0, 0.0), goal=(2.0, 0.0), pushes=pushes)
    assert _run(make_scene, s, _nav(s))[0].outcome == "success"
    shove = scenario(start=(-1.0, 0.0, 0.0), goal=(2.0, 0.0), pushes=(Push(1.0, (0.0, 900.0), 0.3),))
    result, _ = _run(make_scene, shove, _nav(shove))
    assert result.outcome == "fall" and result.spl == 0.0 and result.time_to_goal_s is None


def test_recovers_from_a_side_push_on_a_slippery_floor_with_a_payload(make_scene) -> None:
    # this combination once left the trot in a slow rolled limit cycle (too much tilt feedback)
    s = scenario(start=(-3.0, 0.0, 0.0), goal=(3.0, 0.0), friction_scale=0.6, trunk_mass_delta=2.0,
                 pushes=(Push(3.0, (0.0, 60.0), 0.1),))  # fmt: skip
    result, _ = _run(make_scene, s, _nav(s), seed=1)
    assert result.outcome == "success" and result.time_to_goal_s < 20.0, result


def test_a_box_in_the_way_is_walked_around_without_contact(make_scene) -> None:
    s = scenario(start=(-3.0, 0.0, 0.0), goal=(3.0, 0.0), obstacles=((0.0, 0.3, 0.3, 1.5),))
    result, trace = _run(
        make_scene, s, make_controller("oracle", s, None, np.random.default_rng(0)), "oracle"
    )
    assert result.outcome == "success" and result.wall_contacts == 0
    assert max(abs(y) for _, _, y, _, _ in trace.pose) > 1.0 and result.shortest_m > 5.6


def test_timeout_and_wall_contacts(make_scene) -> None:
    # a screen hides the light: the robot is still searching at the timeout
    s = scenario(
        start=(0.0, 0.0, 0.0), goal=(3.0, 0.0), light=(3.0, 0.0, 0.6), obstacles=((2.0, 0.0, 0.1, 1.0),)
    )
    result, trace = _run(make_scene, s, _nav(s), timeout=8.0)
    assert result.outcome == "timeout" and result.sim_time_s >= 8.0 - 1e-6
    assert {c[4] for c in trace.commands} == {"search"}
    walk = scenario(start=(0.0, 0.0, 0.0), goal=(4.0, 4.0))
    rw, _ = _run(
        make_scene,
        walk,
        RandomWalk(Occupancy(walk.room_size), np.random.default_rng(1)),
        "random",
        timeout=5.0,
    )
    assert rw.outcome in {"timeout", "success"} and rw.path_length_m > 0.5


def test_score_is_a_function_of_the_trace() -> None:
    s = scenario(start=(0.0, 0.0, 0.0), goal=(3.0, 4.0), goal_radius=0.5)
    trace = Trace(
        pose=[(0.0, 0.0, 0.0, 0.28, 0.0), (1.0, 3.0, 0.0, 0.28, 0.0), (2.0, 3.0, 4.0, 0.28, 0.0)],
        commands=[(0.0, 0.5, 0.0, 0.0, "follow"), (1.0, 0.5, 0.0, 0.0, "approach")],
        outcome=Outcome.SUCCESS, end_s=2.0, goal_s=1.0, wall_contacts=2, wall_s=0.5,
    )  # fmt: skip
    r = score(trace, s, "policy", 1)
    assert r.path_length_m == 7.0 and r.shortest_m == 4.5 and r.spl == round(4.5 / 7.0, 4)
    assert r.approach_fraction == round(4 / 7, 4) and r.wall_contacts == 2 and r.real_time_factor == 4.0
    assert r.plan_fraction == round(3 / 7, 4) and r.search_fraction == 0.0
    assert score(Trace(pose=trace.pose, outcome=Outcome.FALL), s, "policy", 1).spl == 0.0
