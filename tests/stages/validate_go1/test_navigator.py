"""The navigator: its cue from what it saw, search, the rules' targets, routes, plans and arrival."""

from __future__ import annotations

import math
from itertools import pairwise

import numpy as np
import pytest

from stages.validate_go1.navigator import LightMemory, Mode, Navigator, Search
from stages.validate_go1.occupancy import Occupancy
from stages.validate_go1.sensing import LightReading
from stages.validate_go1.steering import CommandShaper, FollowParams, pursue
from tests.stages.validate_go1.conftest import LinePlanner

UNSEEN = LightReading(False)
ROOM = (10.0, 10.0)


def _seen(x: float, y: float) -> LightReading:
    return LightReading(True, 0.0, 1.0, (x, y))


def test_pursue_turns_in_place_then_drives() -> None:
    p = FollowParams()
    vx, _, wz = pursue(0.0, 0.0, 0.0, (-1.0, 0.1), p, final=False)
    assert vx == 0.0 and wz == p.max_turn  # target behind: turn only
    vx, _, wz = pursue(0.0, 0.0, 0.0, (3.0, 0.0), p, final=False)
    assert vx == p.cruise and wz == 0.0
    vx, _, _ = pursue(0.0, 0.0, 0.0, (0.2, 0.0), p, final=True)
    assert math.isclose(vx, p.speed_gain * 0.2)  # slows down close in


def test_shaper_smooths_and_rate_limits() -> None:
    p = FollowParams()
    shaper = CommandShaper(p)
    first = shaper((0.5, 0.0, 0.8))
    assert (
        first[0] <= p.max_accel[0] * p.decide_dt + 1e-12 and first[2] <= p.max_accel[1] * p.decide_dt + 1e-12
    )
    turns = [shaper((0.5, 0.0, s))[2] for s in [0.8, -0.8] * 10]  # a plan swinging the yaw rate
    assert max(abs(a - b) for a, b in pairwise(turns)) <= p.max_accel[1] * p.decide_dt + 1e-12
    assert max(abs(t) for t in turns) < 0.5 * p.max_turn  # the swings are smoothed away
    for _ in range(40):
        out = shaper((0.0, 0.0, 0.0))
    assert out == (0.0, 0.0, 0.0)


def test_memory_gives_the_cue_of_the_circle_seen() -> None:
    memory = LightMemory()
    for k in range(40):
        a = 0.2 * k
        memory.add(0.1 * k, _seen(1.0 + 1.5 * math.cos(a), -2.0 + 1.5 * math.sin(a)))
    memory.add(4.0, UNSEEN)
    cue = memory.cue(4.0)
    np.testing.assert_allclose(cue.point("centre")[0], [1.0, -2.0], atol=1e-6)
    np.testing.assert_allclose(cue.point("latest")[0], memory.xy[-1])
    assert cue.scalar("fitted")[0] == 1.0 and len(memory.t) == 40


def test_searches_free_reachable_viewpoints_nearest_first() -> None:
    occ = Occupancy(ROOM, ((0.0, 0.0, 0.6, 0.6),))  # a box on the room's centre
    search = Search(occ, (3.5, 3.5))
    assert all(occ.free(*v) for v in search.viewpoints) and len(search.viewpoints) == 5
    assert math.dist(search.viewpoints[0], (2.5, 2.5)) < 0.2  # the nearest quadrant first, not the centre
    assert math.dist(search.viewpoints[-1], (0.0, 0.0)) > 0.9  # the centre moved off the box
    walled = Occupancy(ROOM, ((-2.5, 0.0, 2.5, 0.05), (0.0, -2.5, 0.05, 2.5)))  # the SW quadrant sealed
    assert len(Search(walled, (3.0, 3.0)).viewpoints) == 4


def test_nothing_seen_searches_then_each_rule_walks_to_its_point() -> None:
    nav = Navigator(Occupancy(ROOM), (0.0, 0.0), "chase")
    nav.command(0.0, 0.0, 0.0, 0.0, UNSEEN)
    assert nav.mode is Mode.SEARCH
    targets = {}
    for rule in ("chase", "running_mean", "circle_fit"):
        nav = Navigator(Occupancy(ROOM), (0.0, 0.0), rule)
        for k in range(30):  # a light circling (3, 0) at 1 m
            nav.command(0.1 * k, -3.0, 0.0, 0.0, _seen(3.0 + math.cos(0.3 * k), math.sin(0.3 * k)))
        assert nav.mode is Mode.APPROACH and nav.plans == []
        targets[rule] = nav._target
    assert math.dist(targets["circle_fit"], (3.0, 0.0)) < 1e-6
    assert math.dist(targets["chase"], (3.0 + math.cos(8.7), math.sin(8.7))) < 1e-6
    assert 0.05 < math.dist(targets["running_mean"], (3.0, 0.0)) < 0.5  # biased towards the arc seen
    oracle = Navigator(Occupancy(ROOM), (0.0, 0.0), "oracle", goal=(4.9, 4.9))
    oracle.command(0.0, 0.0, 0.0, 0.0, UNSEEN)  # told the goal: no search
    assert (
        oracle.mode is Mode.APPROACH and oracle._target is not None and Occupancy(ROOM).free(*oracle._target)
    )
    with pytest.raises(ValueError, match="oracle"):
        Navigator(Occupancy(ROOM), (0.0, 0.0), "oracle")


def test_policy_follows_its_plan_then_approaches_and_arrives() -> None:
    planner = LinePlanner()
    nav = Navigator(Occupancy(ROOM), (0.0, 0.0), "policy", planner=planner)
    nav.command(0.0, 0.0, 0.0, 0.0, _seen(3.0, 0.0))
    assert nav.mode is Mode.FOLLOW and len(nav.plans) == 1 and planner.calls == 1
    nav.command(0.1, 3.0, 0.0, 0.0, _seen(3.0, 0.0))  # at the light: arrived
    assert nav.mode is Mode.ARRIVED
    nav.command(0.2, 3.0, 0.0, 0.0, _seen(3.1, 0.0))  # the estimate moves a little: stays
    assert nav.mode is Mode.ARRIVED and planner.calls == 1
    nav.command(0.3, 3.0, 0.0, 0.0, _seen(9.0, 0.0))  # far: off again, with a new plan
    assert nav.mode is not Mode.ARRIVED and planner.calls == 2


def test_the_route_goes_around_a_box() -> None:
    occ = Occupancy(ROOM, ((0.0, 0.0, 0.2, 2.0),))
    nav = Navigator(occ, (-3.0, 0.0), "oracle", goal=(3.0, 0.0))
    nav.command(0.0, -3.0, 0.0, 0.0, UNSEEN)
    route = nav.follower.route
    assert len(route) >= 2 and all(occ.segment_free(a, b) for a, b in pairwise([(-3.0, 0.0), *route]))
    assert max(abs(y) for _, y in route) > 2.0  # around the end of the box
