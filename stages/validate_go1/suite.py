"""The default validation suite: a static-light group and a hidden-goal group, drawn from one seed.

``static_light`` (``n_static`` scenarios, default 12, ``s00``...): DeFINE's 10 x 10 m room. Goals
cycle through DeFINE's own goal positions (``end_N`` of its shipped scenarios: (3, -4), (-4, 3), (2, 1),
(-3, -1)) and positions absent from the training data; starts through DeFINE's start corners and novel
ones, headings uniform. The light hangs ``LIGHT_HEIGHT`` m up, ``LIGHT_OFFSET`` m from the goal centre
(goal radius 0.3 m): walking to the light solves these, they test the walking.

``hidden_goal`` (``n_hidden`` scenarios, default 24, ``h00``...): the DeFINE task. The light circles
the goal like DeFINE's fly (radius 0.75 m as in DeFINE's training blocks or 1.5 m as in its test blocks,
1 rad/s, a random phase); the goal disc (radius ``HIDDEN_GOAL_RADIUS``, DeFINE's 0.5 m) is marked by
nothing. Layouts are DeFINE's room with its goals and start corners, and six novel rooms from 6 x 6 to
12 x 9 m, four of them with boxes or partitions between start and goal. Every third scenario's light
jitters (0.1 m), every fourth blinks (lit 70 % of the time).

Every scenario draws its foot/floor friction scale from ``U(0.7, 1.3)`` and a trunk payload from
``U(-0.5, 2.0)`` kg; half of them a push of 30-60 N for 0.1 s at 3-8 s: every second static-light
scenario, and in the hidden group one of each layout's two orbits, alternately the narrow and the wide
one (scenario ``i`` is pushed when ``i mod 4`` is 1 or 2), so the push and the orbit's radius are
crossed, not confounded (up to code version ``go1-validation/5`` every wide orbit was pushed and every
narrow one not, and a miss in the pushed rooms could not be told from one in the wide circles).
Everything comes from ``np.random.default_rng(seed)`` (the hidden group from ``default_rng([seed, 1])``):
same seed, same suite.
"""

from __future__ import annotations

import math

import numpy as np

from stages.validate_go1.scenarios import LIGHT_HEIGHT, LightOrbit, Push, Scenario

__all__ = ["HIDDEN_GOAL_RADIUS", "LIGHT_OFFSET", "default_suite", "hidden_goal_suite", "static_light_suite"]

LIGHT_OFFSET = 0.15  # m from the goal centre
HIDDEN_GOAL_RADIUS = 0.5  # m, DeFINE's goal disc
ORBIT_RADII = (0.75, 1.5)  # m, DeFINE's fly_training_radius and fly_test_radius
ROOM = (10.0, 10.0)
DEFINE_GOALS = ((3.0, -4.0), (-4.0, 3.0), (2.0, 1.0), (-3.0, -1.0))
NOVEL_GOALS = ((0.0, 0.0), (3.5, 3.0), (-1.5, -3.5), (4.0, 0.5), (-2.0, 2.0), (1.0, 3.8))
DEFINE_STARTS = ((-4.5, -4.5), (4.5, 4.5))
NOVEL_STARTS = ((-4.0, 0.0), (0.0, -4.2), (4.2, -3.5), (-3.5, 4.2))
MIN_START_GOAL = 2.0  # m: closer start/goal pairs are skipped

Box = tuple[float, float, float, float]
# (room, start xy, goal, obstacles, novel): DeFINE's room with its goals (those whose 1.5 m circle fits in the
# room take both radii), then the novel rooms.
_Layout = tuple[tuple[float, float], tuple[float, float], tuple[float, float], tuple[Box, ...], bool]
HIDDEN_LAYOUTS: tuple[_Layout, ...] = (
    (ROOM, (-4.5, -4.5), (2.0, 1.0), (), False),
    (ROOM, (4.5, 4.5), (-3.0, -1.0), (), False),
    (ROOM, (4.5, 4.5), (2.0, 1.0), (), False),
    (ROOM, (-4.5, -4.5), (-3.0, -1.0), (), False),
    (ROOM, (-4.5, -4.5), (3.0, -4.0), (), False),
    (ROOM, (4.5, 4.5), (-4.0, 3.0), (), False),
    ((6.0, 6.0), (-2.2, -2.2), (1.2, 1.0), (), True),
    ((8.0, 6.0), (-3.3, 2.0), (1.8, -0.8), ((-0.8, 0.6, 0.35, 0.35),), True),
    ((12.0, 9.0), (-5.2, -3.7), (3.5, 2.0), ((0.0, -0.5, 0.1, 2.5),), True),
    ((9.0, 7.0), (3.8, -2.8), (-2.0, 1.2), ((1.0, -0.7, 0.5, 0.3),), True),
    ((7.0, 10.0), (-2.8, -4.2), (1.0, 2.5), (), True),
    ((12.0, 8.0), (5.0, 3.0), (-3.0, -1.5), ((1.5, 0.5, 2.0, 0.1),), True),
)


def _push(rng: np.random.Generator) -> Push:
    direction = rng.uniform(-math.pi, math.pi)
    strength = rng.uniform(30.0, 60.0)
    return Push(
        round(float(rng.uniform(3.0, 8.0)), 3),
        (round(strength * math.cos(direction), 3), round(strength * math.sin(direction), 3)),
        0.1,
    )


def _body(rng: np.random.Generator) -> tuple[float, float]:
    """(friction scale, trunk payload kg)."""
    return round(float(rng.uniform(0.7, 1.3)), 3), round(float(rng.uniform(-0.5, 2.0)), 3)


def _disturbances(rng: np.random.Generator, pushed: bool) -> tuple[float, tuple[Push, ...], float, float]:
    """A scenario's heading, pushes (one when ``pushed``), friction scale and payload, drawn in this order."""
    pushes = (_push(rng),) if pushed else ()
    heading = round(float(rng.uniform(-math.pi, math.pi)), 4)
    friction, payload = _body(rng)
    return heading, pushes, friction, payload


def static_light_suite(rng: np.random.Generator, n: int) -> list[Scenario]:
    """The static-light group (module doc)."""
    goals = [(g, False) for g in DEFINE_GOALS] + [(g, True) for g in NOVEL_GOALS]
    starts = [(s, False) for s in DEFINE_STARTS] + [(s, True) for s in NOVEL_STARTS]
    out: list[Scenario] = []
    k = 0
    while len(out) < n:
        (goal, goal_novel), (start, start_novel) = (
            goals[k % len(goals)],
            starts[(k * 7 + k // 10) % len(starts)],
        )
        k += 1
        if math.dist(goal, start) < MIN_START_GOAL:
            continue
        i = len(out)
        angle = rng.uniform(-math.pi, math.pi)
        light = (
            goal[0] + LIGHT_OFFSET * math.cos(angle),
            goal[1] + LIGHT_OFFSET * math.sin(angle),
            LIGHT_HEIGHT,
        )
        heading, pushes, friction, payload = _disturbances(rng, pushed=i % 2 == 1)
        out.append(
            Scenario(
                name=f"s{i:02d}",
                room_size=ROOM,
                start=(start[0], start[1], heading),
                goal=goal,
                light=(round(light[0], 4), round(light[1], 4), round(light[2], 4)),
                pushes=pushes,
                group="static_light",
                novel=goal_novel or start_novel,
                friction_scale=friction,
                trunk_mass_delta=payload,
            )
        )
    return out


def hidden_goal_suite(rng: np.random.Generator, n: int) -> list[Scenario]:
    """The hidden-goal group (module doc): layouts cycled, each with both orbit radii where they fit."""
    out: list[Scenario] = []
    k = 0
    while len(out) < n:
        room, start, goal, boxes, novel = HIDDEN_LAYOUTS[(k // 2) % len(HIDDEN_LAYOUTS)]
        radius = ORBIT_RADII[k % 2]
        k += 1
        if abs(goal[0]) + radius > room[0] / 2 or abs(goal[1]) + radius > room[1] / 2:
            radius = ORBIT_RADII[0]
        i = len(out)
        orbit = LightOrbit(
            radius_m=radius,
            speed_rad_s=1.0,
            phase_rad=round(float(rng.uniform(-math.pi, math.pi)), 4),
            jitter_m=0.1 if i % 3 == 2 else 0.0,
            visible_fraction=0.7 if i % 4 == 3 else 1.0,
        )
        heading, pushes, friction, payload = _disturbances(rng, pushed=i % 4 in (1, 2))
        out.append(
            Scenario(
                name=f"h{i:02d}",
                room_size=room,
                start=(start[0], start[1], heading),
                goal=goal,
                orbit=orbit,
                goal_radius=HIDDEN_GOAL_RADIUS,
                pushes=pushes,
                obstacles=boxes,
                group="hidden_goal",
                novel=novel,
                friction_scale=friction,
                trunk_mass_delta=payload,
            )
        )
    return out


def default_suite(seed: int = 0, n_static: int = 12, n_hidden: int = 24) -> list[Scenario]:
    """Both groups (module doc); the static group draws from ``default_rng(seed)`` as before the hidden one
    existed, the hidden group from ``default_rng([seed, 1])``."""
    rng = np.random.default_rng(seed)
    return static_light_suite(rng, n_static) + hidden_goal_suite(np.random.default_rng([seed, 1]), n_hidden)
