"""The navigator: its cue from what it saw, search, the rules' targets, routes, plans and arrival."""

from __future__ import annotations

import math
from itertools import pairwise

import numpy as np
import pytest

from stages.common.nav.belief import CueSpec
from stages.common.nav.mdp import Grid
from stages.validate_go1.mapping import RangeScan
from stages.validate_go1.navigator import LightMemory, Mode, Navigator, exit_point, route_through
from stages.validate_go1.occupancy import Occupancy, blocked_next_states
from stages.validate_go1.planning import exit_distribution
from stages.validate_go1.search import Search
from stages.validate_go1.sensing import LightReading
from stages.validate_go1.steering import CommandShaper, FollowParams, RouteFollower, pursue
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


def _scan(truth: Occupancy, x: float, y: float, yaw: float, n: int = 90) -> RangeScan:
    """A range scan of the true map from ``(x, y)`` (ray marching; what RangeScanner does in MuJoCo)."""
    angles = yaw + np.arange(n) * 2 * math.pi / n
    w, h = truth.room_size
    d = np.arange(0.0, 8.0, 0.05)
    px, py = x + np.cos(angles)[:, None] * d, y + np.sin(angles)[:, None] * d
    hit = (np.abs(px) >= w / 2) | (np.abs(py) >= h / 2) | ~truth.free_at(px, py)
    first = np.argmax(hit, axis=1)
    ranges = np.where(hit.any(axis=1), d[first], np.inf)
    return RangeScan((x, y), angles, ranges, 8.0)


def test_scans_build_the_map_the_robot_routes_on() -> None:
    box = (0.0, 0.0, 0.2, 2.0)
    truth = Occupancy(ROOM, (box,), clearance=1e-3, cell=0.05)
    sensed = Occupancy(ROOM)
    assert sensed.segment_free((-3.0, 0.0), (3.0, 0.0)) and sensed.version == 0  # unknown counts as free
    sensed.add_scan(_scan(truth, -3.0, 0.0, 0.0))
    assert sensed.version == 1 and not sensed.segment_free((-3.0, 0.0), (3.0, 0.0))
    assert sensed.occupied_at(np.array([-0.15]), np.array([0.0]))[0]  # the box's face it saw
    assert not sensed.occupied_at(np.array([0.25]), np.array([0.0]))[0]  # its far side: not seen
    assert sensed.known[50, 20] and not sensed.known[50, 70]  # in front of the box known, behind it not
    assert not sensed.occupied_at(np.array([4.95]), np.array([0.0]))[0]  # the room's walls are the edge
    route = sensed.path((-3.0, 0.0), (3.0, 0.0))
    assert max(abs(y) for _, y in route) > 2.0  # around the end of the box
    grid = LinePlanner.grid
    assert sensed.blocked_cells(grid)[grid.state_of(np.array([-0.15, 0.0]))]


def test_search_looks_around_then_walks_to_the_unsearched_side_of_a_partition() -> None:
    wall = (0.0, -0.5, 0.1, 4.5)  # a partition with a 1 m gap at the top
    truth = Occupancy(ROOM, (wall,), clearance=1e-3, cell=0.05)
    occ = Occupancy(ROOM)
    search = Search(occ, (-3.0, 0.0), view_half_angle=math.radians(45.0))
    x, y, yaw = -3.0, 0.0, 0.0
    turned = 0.0
    for _ in range(200):
        scan = _scan(truth, x, y, yaw)
        occ.add_scan(scan)
        search.see(scan)
        vx, _, wz = search.step(x, y, yaw)
        turned += abs(wz) * 0.1 if vx == 0.0 else 0.0
        yaw += wz * 0.1
        x, y = x + vx * 0.1 * math.cos(yaw), y + vx * 0.1 * math.sin(yaw)
    assert turned > math.pi  # it looked around before walking
    assert search.looked[20, 4] >= search.look_s  # its own side is searched
    assert search.looked[20, 36] < search.look_s or x > 0.0  # the far side was not, until it went there
    assert search.targets and search.targets[0][1] > 2.0  # its first place: towards the gap
    assert y > 1.5 or x > 0.0  # and it walked there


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


def test_the_hybrid_follows_the_plan_then_approaches_and_arrives() -> None:
    planner = LinePlanner()
    nav = Navigator(Occupancy(ROOM), (0.0, 0.0), "policy+approach", planner=planner)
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


def test_the_policy_stops_where_the_learned_policy_exits(small_policy) -> None:
    from stages.common.nav.policy import Policy  # noqa: PLC0415
    from stages.validate_go1.navigator import PolicyNavigator  # noqa: PLC0415
    from stages.validate_go1.planning import PolicyPlanner  # noqa: PLC0415

    planner = PolicyPlanner(Policy.load(small_policy), ROOM)
    nav = PolicyNavigator(Occupancy(ROOM), (-4.0, -4.0), planner)
    sightings = [_seen(2.0 + 1.5 * math.cos(0.3 * k), 1.0 + 1.5 * math.sin(0.3 * k)) for k in range(40)]
    for k, r in enumerate(sightings):
        nav.command(0.1 * k, -4.0, -4.0, 0.0, r)
    seen = nav.memory
    assert nav.last_decision is not None
    t, at, decision = nav.last_decision
    exit_xy = tuple(decision.waypoints[-1])
    assert nav._exit is not None and math.dist(nav._exit, exit_xy) <= 0.55  # the learned plan's end (a
    assert not decision.stop or nav.mode is Mode.ARRIVED  # stopped robot keeps its place within a cell)
    again = planner.decide(np.array(at), seen, t)  # deterministic: the same decision again
    assert again.stop == decision.stop and np.array_equal(again.waypoints, decision.waypoints)
    x, y = nav._exit
    nav.command(4.0, x, y, 0.0, UNSEEN)  # at the exit: it stops there, unless its new decision there
    moved = math.dist(nav._exit, (x, y)) >= FollowParams().arrive  # goes on (then it walks to that exit)
    assert (nav.mode is Mode.ARRIVED) != moved and nav.plans
    stream = seen.sightings()
    assert len(stream) == 41 and stream.in_view.sum() == 40  # every tick, the unseen one out of view
    zeros = PolicyPlanner(Policy.load(small_policy), ROOM, ablate="zeros")
    assert zeros.decide(np.array(at), seen, t).p_exit != decision.p_exit  # the reward matters
    a, b = (PolicyPlanner(Policy.load(small_policy), ROOM, ablate="random", seed=s) for s in (1, 1))
    assert np.array_equal(
        a.decide(np.zeros(2), seen, 3.9).waypoints, b.decide(np.zeros(2), seen, 3.9).waypoints
    )
    with pytest.raises(ValueError, match="ablate"):
        PolicyPlanner(Policy.load(small_policy), ROOM, ablate="half")


def test_a_route_round_a_wall_is_not_cut_short_by_a_nearer_later_point() -> None:
    occ = Occupancy((12.0, 9.0), ((-2.5, -1.0, 3.5, 0.1),))  # a wall from the west wall to x = 1
    follower = RouteFollower(occ)
    follower.set_route([(1.05, -0.75), (1.05, -1.15), (0.75, -1.35), (-3.0, -3.0)])
    follower.step(-4.0, 3.0, 0.0, final=True)  # the goal, behind the wall, is nearer than the corner
    assert follower.route[0] == (1.05, -0.75)
    follower.step(1.0, -0.9, 0.0, final=True)  # at the corner: the points it cut past are passed
    assert follower.route[0] != (1.05, -0.75) and follower.route[-1] == (-3.0, -3.0)


def test_a_staircase_of_cells_through_free_space_becomes_one_straight_segment() -> None:
    occ = Occupancy(ROOM)
    cells = np.array([(-3.0 + 0.5 * k, -3.0 + 0.5 * (k // 2)) for k in range(11)])  # 2 right, 1 up...
    route = route_through(occ, (-3.0, -3.0), cells[1:])
    assert route == [(-3.0, -3.0), (2.0, -0.5)]  # straight to the plan's last cell
    staircase = sum(math.dist(a, b) for a, b in pairwise(cells))
    assert math.dist(*route) < staircase - 0.4  # 5.59 m against the cells' 6.04 m


def test_a_shortcut_never_crosses_an_occupied_cell() -> None:
    truth = Occupancy(ROOM, ((0.0, 0.5, 0.2, 2.5), (-2.5, -2.0, 0.6, 0.3)), clearance=1e-3, cell=0.05)
    occ = Occupancy(ROOM)
    for x, y in ((-3.0, 0.0), (3.0, 0.0), (-2.5, -4.0), (0.0, 4.2)):
        occ.add_scan(_scan(truth, x, y, 0.0))
    grid = LinePlanner.grid
    nxt = blocked_next_states(grid, occ.blocked_cells(grid))
    rng = np.random.default_rng(0)
    centres = grid.centres()
    for _ in range(40):  # random 8-connected plans of the policy's grid, never into a blocked cell
        s = int(grid.state_of(np.array([-3.0, 0.0])))
        states = [s]
        for _ in range(30):
            moves = [n for n in nxt[states[-1], :8] if n >= 0]
            states.append(int(rng.choice(moves)))
        start = (float(centres[s, 0]), float(centres[s, 1]))
        route = route_through(occ, start, centres[states[1:]])
        assert route[-1] == occ.nearest_free(*centres[states[-1]])
        for a, b in pairwise(route):
            assert occ.segment_free(a, b)  # the body's clearance on the robot's own map
            f = np.linspace(0.0, 1.0, max(2, int(math.dist(a, b) / 0.01)))
            x, y = a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])
            assert not occ.occupied_at(x, y).any()


def test_the_stop_point_is_where_the_learned_exit_mass_lies() -> None:
    cells = np.array([(1.0, 1.0), (1.5, 1.0), (0.5, 1.0), (1.0, 1.5)])
    assert exit_point(cells, np.array([1.0, 0.0, 0.0, 0.0])) == (1.0, 1.0)
    assert exit_point(cells[:3], np.array([0.5, 0.25, 0.25])) == (1.0, 1.0)  # balanced: the centre
    x, y = exit_point(cells, np.array([0.6, 0.3, 0.0, 0.1]))
    assert 1.0 < x < 1.5 and 1.0 < y < 1.5  # towards where the policy would also exit
    assert exit_point(cells, np.zeros(4)) == (1.0, 1.0)  # no mass: the exit cell's centre
    with pytest.raises(ValueError, match="no cells"):
        exit_point(np.zeros((0, 2)), np.zeros(0))


def _memory(readings: list[LightReading], spec: CueSpec) -> LightMemory:
    memory = LightMemory(spec)
    for k, reading in enumerate(readings):
        memory.add(0.1 * k, reading)
    return memory


def test_the_policy_stops_at_its_learned_exit_mass_not_the_cells_centre(small_policy) -> None:
    from stages.common.nav.policy import Policy  # noqa: PLC0415
    from stages.validate_go1.navigator import PolicyNavigator  # noqa: PLC0415
    from stages.validate_go1.planning import PolicyPlanner  # noqa: PLC0415

    planner = PolicyPlanner(Policy.load(small_policy), ROOM)
    seen = [_seen(2.0 + 1.5 * math.cos(0.3 * k), 1.0 + 1.5 * math.sin(0.3 * k)) for k in range(40)]
    first = planner.decide(np.array([-4.0, -4.0]), _memory(seen, planner.cue_spec), 3.9).waypoints[-1]
    stops = 0
    for start in ((-4.0, -4.0), (first[0] - 0.6, first[1]), (first[0], first[1] - 0.9), tuple(first)):
        nav = PolicyNavigator(Occupancy(ROOM), start, planner)
        for k, reading in enumerate(seen):
            nav.command(0.1 * k, *start, 0.0, reading)
        assert nav.last_decision is not None and nav._exit_cell is not None and nav._exit is not None
        t, _, decision = nav.last_decision
        exit_cell = decision.waypoints[-1]
        assert nav._exit_cell == tuple(exit_cell)
        cells, p_exit = planner.exit_mass(nav.memory, t, decision.waypoints)
        assert np.array_equal(cells[0], exit_cell) and 4 <= len(cells) <= 9
        assert np.abs(cells - exit_cell).max() <= planner.cell_size + 1e-9  # the exit cell, its neighbours
        assert np.all((p_exit >= 0) & (p_exit <= 1))
        if math.dist(start, exit_cell) > nav.refine_within:  # far: walks towards the exit cell's centre
            assert nav._exit == tuple(exit_cell)
        else:  # near: stops where the learned exit mass lies
            assert nav._exit == nav.occupancy.nearest_free(*exit_point(cells, p_exit))
            stops += math.dist(nav._exit, exit_cell) > 1e-3
            assert nav.mode is Mode.ARRIVED or nav.follower.route[-1] == nav._exit
    assert stops  # somewhere the stop point is not the cell's centre
    assert p_exit.sum() <= 1.0 + 1e-9  # a share of the one exit the soft policy makes
    exit_cell = decision.waypoints[-1]
    here = planner.decide(exit_cell, nav.memory, t)  # the mass is the learned soft policy's: from the exit
    own = planner.exit_mass(nav.memory, t, exit_cell[None, :])  # cell itself, at least its p_exit there
    assert here.p_exit - 1e-9 <= own[1][0] <= 1.0


def test_the_exit_distribution_carries_the_soft_policy_forward() -> None:
    grid = Grid((4.0, 2.0), 1.0)  # 4 x 2 cells: the soft policy goes from cell 0 east to cell 1 or exits
    nxt = blocked_next_states(grid, np.zeros(grid.n_states, dtype=bool))
    q = np.full((3, grid.n_states, 9), -np.inf)
    east = next(a for a in range(8) if nxt[0, a] == 1)
    q[:, 0, east], q[:, 0, 8] = 0.0, np.log(1 / 3)  # at 0: east with 3/4, exit with 1/4
    q[:, 1, 8] = 0.0  # at 1: always exit
    mass = exit_distribution(q, nxt, 0)
    assert mass == pytest.approx([0.25, 0.75, 0, 0, 0, 0, 0, 0])


def test_a_close_last_point_behind_is_stepped_to_without_turning() -> None:
    p = FollowParams()
    vx, vy, wz = pursue(0.0, 0.0, 0.0, (-0.5, 0.1), p, final=True)  # 0.5 m behind: step back, no turn
    assert wz == 0.0 and vx < 0.0 and vy > 0.0 and math.hypot(vx, vy) == pytest.approx(p.step_speed)
    vx, vy, wz = pursue(0.0, 0.0, math.pi / 2, (0.3, 0.0), p, final=True)  # to its right: step right
    assert wz == 0.0 and vx == pytest.approx(0.0, abs=1e-12) and vy < 0.0
    assert pursue(0.0, 0.0, 0.0, (-2.0, 0.1), p, final=True)[2] == p.max_turn  # far behind: turns
    assert pursue(0.0, 0.0, 0.0, (-0.5, 0.1), p, final=False)[2] == p.max_turn  # not the last point
    open_floor, by_wall = RouteFollower(Occupancy(ROOM)), RouteFollower(Occupancy(ROOM))
    open_floor.set_route([(0.0, 0.0)])
    assert open_floor.step(0.3, 0.0, 0.0, final=True)[2] == 0.0  # room beyond it: steps back
    by_wall.set_route([(4.62, 0.0)])  # 0.38 m from the east wall: the rear knees would touch it
    assert abs(by_wall.step(4.35, 0.0, math.pi, final=True)[2]) == p.max_turn  # turns instead
