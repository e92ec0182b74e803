"""Episodes end on success, fall or timeout, with honest metrics."""

from __future__ import annotations

import numpy as np

from stages.validate_go1.baselines import RandomWalk, straight_to_light
from stages.validate_go1.episode import run_episode
from stages.validate_go1.gait import GaitController
from stages.validate_go1.navigator import FollowParams, Navigator
from stages.validate_go1.scenarios import Push
from stages.validate_go1.sensing import LightSensor
from tests.stages.validate_go1.conftest import LinePlanner, scenario


def _run(make_scene, s, controller, name="straight", timeout=30.0, seed=0):
    scene, data = make_scene(s)
    rng = np.random.default_rng(seed)
    return run_episode(
        scene,
        data,
        s,
        controller,
        controller_name=name,
        gait=GaitController(),
        sensor=LightSensor(scene, rng),
        timeout_s=timeout,
    )


def test_straight_baseline_reaches_the_goal(make_scene) -> None:
    s = scenario(start=(-1.0, 0.0, 2.0), goal=(1.5, 0.5))
    result, trace = _run(make_scene, s, straight_to_light(s.room_size))
    assert result.outcome == "success" and result.success
    assert result.final_distance_m < s.goal_radius
    assert 0.8 < result.spl <= 1.0 and result.shortest_m < result.path_length_m
    assert result.time_to_goal_s is not None and result.time_to_goal_s < 20
    assert result.wall_contacts == 0 and result.approach_fraction == 1.0
    assert trace.pose[0][1:3] == (-1.0, 0.0) and len(trace.commands) > 10
    assert result.real_time_factor > 1.0


def test_policy_navigator_walks_the_plan(make_scene) -> None:
    s = scenario(start=(-2.0, -1.0, 0.0), goal=(1.0, 1.0), friction_scale=0.8, trunk_mass_delta=1.5)
    planner = LinePlanner()
    result, trace = _run(make_scene, s, Navigator(s.room_size, planner), name="policy")
    assert result.outcome == "success"
    assert result.plans >= 1 and len(trace.plan_times) == result.plans
    assert result.approach_fraction < 0.5  # most of the way on the plan's waypoints
    assert {row[4] for row in trace.commands} >= {"follow"}


def test_a_push_does_not_topple_it_but_a_shove_does(make_scene) -> None:
    push = Push(1.0, (0.0, 50.0), 0.1)
    s = scenario(start=(-1.0, 0.0, 0.0), goal=(2.0, 0.0), push=push)
    assert _run(make_scene, s, straight_to_light(s.room_size))[0].outcome == "success"
    shove = scenario(start=(-1.0, 0.0, 0.0), goal=(2.0, 0.0), push=Push(1.0, (0.0, 900.0), 0.3))
    result, _ = _run(make_scene, shove, straight_to_light(s.room_size))
    assert result.outcome == "fall" and result.spl == 0.0 and result.time_to_goal_s is None


def test_recovers_from_a_side_push_on_a_slippery_floor_with_a_payload(make_scene) -> None:
    # this combination once left the trot in a slow rolled limit cycle (too much tilt feedback)
    s = scenario(start=(-3.0, 0.0, 0.0), goal=(3.0, 0.0), friction_scale=0.6, trunk_mass_delta=2.0,
                 push=Push(3.0, (0.0, 60.0), 0.1))  # fmt: skip
    result, _ = _run(make_scene, s, straight_to_light(s.room_size), seed=1)
    assert result.outcome == "success" and result.time_to_goal_s < 20.0, result


def test_timeout_and_wall_contacts(make_scene) -> None:
    # a screen hides the light: the robot is still turning in place, searching, at the timeout
    s = scenario(
        start=(0.0, 0.0, 0.0), goal=(3.0, 0.0), light=(3.0, 0.0, 0.6), obstacles=((2.0, 0.0, 0.1, 1.0),)
    )
    result, _ = _run(make_scene, s, straight_to_light(s.room_size, None), timeout=8.0)
    assert result.outcome == "timeout" and result.sim_time_s >= 8.0 - 1e-6
    walk = scenario(start=(0.0, 0.0, 0.0), goal=(4.0, 4.0))
    rw, _ = _run(
        make_scene, walk, RandomWalk(walk.room_size, np.random.default_rng(1)), "random", timeout=5.0
    )
    assert rw.outcome in {"timeout", "success"} and rw.path_length_m > 0.5


def test_walking_into_a_wall_is_counted(make_scene) -> None:
    # straight at the east wall: the light (and goal) sit in the wall's corner region beyond reach
    s = scenario(start=(3.5, 0.0, 0.0), goal=(4.9, 0.0), light=(4.95, 0.0, 0.6), goal_radius=0.05)
    nav = straight_to_light(s.room_size, FollowParams(wall_margin=0.0))  # no margin: aims into the wall
    result, _ = _run(make_scene, s, nav, timeout=6.0)
    assert result.wall_contacts >= 1
