"""Simulated participants believe what they saw: the arc's centre, their own biases, never the goal."""

from __future__ import annotations

import dataclasses
import inspect
import math

import numpy as np
import pytest

from stages.common.nav.stimulus import FlySpec, fly_path
from stages.simulate.mind import Mind
from stages.simulate.motion import Body
from stages.simulate.participant import Traits, TrialContext, plan_trial
from stages.simulate.perception import BeliefBias, Eyes, Memory, believe

CENTRE = (3.0, -4.0)
T0 = 1767.109
PERFECT = Eyes(fov_half_deg=180.0, fog_m=100.0, bearing_sd_deg=0.0, range_sd=0.0, gain=1.0)


def _observed(
    duration: float, eyes: Eyes, seed: int = 0, offset: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """The fly watched from the start corner for ``duration`` seconds at 10 Hz."""
    spec = FlySpec(radius=0.75, speed=1.0, offset=offset, step=0.005, min_height=0.75, max_height=1.25)
    path = fly_path(T0, duration, CENTRE, spec, seed)
    t = T0 + np.arange(0.0, duration, 0.1)
    rng = np.random.default_rng(seed)
    xy = np.array([eyes.register(-4.5, -4.5, path.position(float(s)), rng) for s in t])
    return t, xy


def test_the_goal_is_no_argument_of_the_belief() -> None:
    assert "goal" not in " ".join(inspect.signature(believe).parameters)
    t, xy = _observed(3.0, PERFECT)
    assert believe(t, xy, BeliefBias()) == believe(t.copy(), xy.copy(), BeliefBias())
    assert believe(t[:0], xy[:0], BeliefBias()) is None


def test_beliefs_converge_to_the_circle_centre_as_more_arc_is_seen() -> None:
    errors = []
    for duration in (0.4, 1.5, 3.0, 6.3):
        t, xy = _observed(duration, PERFECT)
        b = believe(t, xy, BeliefBias())
        assert b is not None
        errors.append(math.dist(b, CENTRE))
    assert errors[0] > 0.4 and errors[-1] < 1e-6, errors  # a few points: near the arc; a full circle: exact
    assert errors == sorted(errors, reverse=True), errors
    # with perceptual noise and the jitter, a long look still ends near the centre, a glance does not
    noisy = Eyes(fov_half_deg=180.0, fog_m=100.0, bearing_sd_deg=2.0, range_sd=0.08, gain=1.0)
    glance = believe(*_observed(0.4, noisy, seed=3, offset=0.5), BeliefBias())
    look = believe(*_observed(12.0, noisy, seed=3, offset=0.5), BeliefBias())
    assert glance is not None and look is not None
    assert math.dist(look, CENTRE) < 0.35 < math.dist(glance, CENTRE)


def test_biases_pull_the_belief_toward_the_fly_and_a_memory() -> None:
    t, xy = _observed(6.3, PERFECT)
    centre = believe(t, xy, BeliefBias())
    pulled = believe(t, xy, BeliefBias(pull_latest=0.5))
    remembered = believe(t, xy, BeliefBias(memory_weight=0.5), memory=(0.0, 0.0))
    assert centre is not None and pulled is not None and remembered is not None
    np.testing.assert_allclose(pulled, (np.array(centre) + xy[-1]) / 2, atol=1e-9)
    np.testing.assert_allclose(remembered, np.array(centre) / 2, atol=1e-9)


def test_depth_gain_puts_the_seen_fly_farther_along_the_line_of_sight() -> None:
    eyes = dataclasses.replace(PERFECT, gain=1.5)
    seen = eyes.register(0.0, 0.0, (0.0, 4.0), np.random.default_rng(0))
    assert seen == pytest.approx((0.0, 6.0))
    assert not Eyes(45.0, 100.0, 0.0, 0.0, 1.0).sees(0.0, 0.0, 0.0, (0.0, -4.0))  # behind: not seen
    assert not Eyes(45.0, 3.0, 0.0, 0.0, 1.0).sees(0.0, 0.0, 0.0, (0.0, 4.0))  # in the fog: not seen


def test_moving_the_goal_changes_nothing_the_participant_does_with_the_same_fly() -> None:
    """Plans and beliefs from two contexts that differ only in the goal (the fly kept where it was)."""
    traits = Traits.draw(np.random.default_rng(5))
    base = TrialContext(
        start=(-4.5, -4.5, 45.0),
        goals=((3.0, -4.0), (-4.0, 3.0)),
        goal_index=0,
        trials_done=4,
        fly_radius=0.75,
        fly_speed=1.0,
        start_time=T0,
        walls=True,
    )
    moved = dataclasses.replace(base, goals=((1.0, 1.0), (-2.0, 2.5)), goal_index=1)
    spec = FlySpec(radius=0.75, speed=1.0, offset=0.5, step=0.005, min_height=0.75, max_height=1.25)
    flies = (fly_path(T0, 30.0, CENTRE, spec, 11),)
    beliefs = []
    for ctx in (base, moved):
        rng = np.random.default_rng(9)
        plan = plan_trial(ctx, traits, rng)
        mind = Mind(plan, flies=flies, follow=(0,), memory=Memory(), t0=T0, rng=rng)
        body = Body(-4.5, -4.5, 80.0)
        trace = []
        for k in range(60):  # walk toward the fly's corner, looking
            t = T0 + 0.1 * k
            body.x, body.z = -4.5 + 0.1 * k, -4.5 + 0.005 * k
            trace.append(mind.update(t, body))
        beliefs.append((plan, trace))
    assert beliefs[0][0] == beliefs[1][0]
    assert beliefs[0][1] == beliefs[1][1]
    final = beliefs[0][1][-1]
    assert final is not None and math.dist(final, CENTRE) < 1.5  # formed from the fly it saw


def test_every_fly_shown_is_seen_and_each_kept_apart() -> None:
    """Two flies in view: both are registered, each near its own circle; the belief is the followed one's."""
    traits = Traits.draw(np.random.default_rng(2))
    ctx = TrialContext(
        start=(0.0, -4.5, 0.0),
        goals=((-2.0, 2.0), (2.0, 2.0)),
        goal_index=1,
        trials_done=8,
        fly_radius=0.75,
        fly_speed=1.0,
        start_time=T0,
        walls=True,
    )
    spec = FlySpec(radius=0.75, speed=1.0, offset=0.5, step=0.005, min_height=0.75, max_height=1.25)
    flies = tuple(fly_path(T0, 30.0, g, spec, 20 + k) for k, g in enumerate(ctx.goals))
    rng = np.random.default_rng(4)
    plan = dataclasses.replace(plan_trial(ctx, traits, rng), eyes=PERFECT)
    mind = Mind(plan, flies=flies, follow=(1,), memory=Memory(), t0=T0, rng=rng)
    body = Body(0.0, -4.5, 0.0)  # facing +z: both flies in view
    for k in range(40):
        mind.update(T0 + 0.1 * k, body)
    for goal, (ts, xys) in zip(ctx.goals, mind.seen, strict=True):
        assert len(ts) == 40
        assert all(abs(math.dist(p, goal) - 0.75) <= 0.5 + 1e-9 for p in xys)
    assert mind.ts is mind.seen[1][0] and mind.belief is not None
    assert math.dist(mind.belief, ctx.goals[1]) < math.dist(mind.belief, ctx.goals[0])
