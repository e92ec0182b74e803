"""The navigator: search, follow the plan's waypoints, close in on the light; replanning."""

from __future__ import annotations

import math

import numpy as np

from stages.validate_go1.navigator import FollowParams, Navigator, pursue
from stages.validate_go1.sensing import LightReading
from tests.stages.validate_go1.conftest import LinePlanner

SEEN = LightReading(True, 0.0, 3.0, (3.0, 0.0))
UNSEEN = LightReading(False)


def test_pursue_turns_in_place_then_drives() -> None:
    p = FollowParams()
    vx, _, wz = pursue(0.0, 0.0, 0.0, (-1.0, 0.1), p, final=False)
    assert vx == 0.0 and wz == p.max_turn  # target behind: turn only
    vx, _, wz = pursue(0.0, 0.0, 0.0, (3.0, 0.0), p, final=False)
    assert vx == p.cruise and wz == 0.0
    vx, _, _ = pursue(0.0, 0.0, 0.0, (0.2, 0.0), p, final=True)
    assert math.isclose(vx, p.speed_gain * 0.2)  # slows down close in


def test_searches_until_the_light_is_seen() -> None:
    nav = Navigator((10.0, 10.0), LinePlanner())
    turn = (0.0, 0.0, FollowParams().search_turn)
    assert nav.command(1.0, 1.0, 0.0, UNSEEN) == turn
    assert nav.mode == "search"
    for _ in range(200):  # a full turn in place, then off to the first viewpoint (the centre)
        twist = nav.command(1.0, 1.0, 0.0, UNSEEN)
    assert twist == (0.0, 0.0, -FollowParams().max_turn)  # (0, 0) lies behind, to the right: turn right
    assert nav.command(0.1, 0.1, 0.0, UNSEEN) == turn  # at the viewpoint: turn again
    nav.command(0.0, 0.0, 0.0, SEEN)
    assert nav.mode == "follow" and len(nav.plans) == 1


def test_follows_waypoints_then_approaches() -> None:
    planner = LinePlanner()
    nav = Navigator((10.0, 10.0), planner)
    nav.command(0.0, 0.0, 0.0, SEEN)
    wps = nav.waypoints
    assert wps is not None and np.allclose(wps[-1], [3.0, 0.0])
    nav.command(2.9, 0.0, 0.0, SEEN)  # past every waypoint
    assert nav.mode == "approach"
    assert planner.calls == 1


def test_replans_when_the_estimate_moves_and_keeps_off_walls() -> None:
    planner = LinePlanner()
    nav = Navigator((10.0, 10.0), planner, FollowParams(alpha=1.0))
    nav.command(0.0, 0.0, 0.0, SEEN)
    nav.command(0.0, 0.0, 0.0, LightReading(True, 0.0, 6.0, (4.99, 4.99)))
    assert planner.calls == 2
    assert (
        nav.waypoints is not None and np.abs(nav.waypoints).max() <= 5.0 - FollowParams().wall_margin + 1e-9
    )


def test_straight_mode_has_no_plan() -> None:
    nav = Navigator((10.0, 10.0), None)
    vx, _, _ = nav.command(0.0, 0.0, 0.0, SEEN)
    assert nav.mode == "approach" and vx > 0 and nav.plans == []
