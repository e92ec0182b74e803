"""The robot's planner plans when training does (decision epochs with a new in-view sighting) and follows the
plan in force between them; each plan's decision is the policy's own (contract C)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from stages.common.nav.policy import Policy
from stages.common.nav.reward import epochs
from stages.validate_go1.navigator import LightMemory
from stages.validate_go1.planning import PolicyPlanner
from stages.validate_go1.sensing import LightReading

ROOM = (10.0, 10.0)


def _memory(policy: Policy, ticks: int, dark: range) -> LightMemory:
    """10 Hz readings of a light circling (1.5, 1), out of view on the ticks in ``dark``."""
    memory = LightMemory(policy.features.cue)
    for k in range(ticks):
        xy = (1.5 + 1.2 * math.cos(0.3 * k), 1.0 + 1.2 * math.sin(0.3 * k))
        memory.add(0.1 * k, LightReading(False) if k in dark else LightReading(True, 0.0, 1.0, xy))
    return memory


def test_plans_at_trainings_epochs_and_follows_the_plan_in_force(small_policy) -> None:
    policy = Policy.load(small_policy)
    assert policy.feature_kind == "sightings"
    planner = PolicyPlanner(policy, ROOM)
    every = planner.replan_s  # the light unseen from just after the 1st epoch to just after the 2nd
    ticks, dark = math.ceil(4.5 * every / 0.1), range(math.floor(10 * every) + 1, math.ceil(21 * every))
    memory = _memory(policy, ticks, dark)
    made: dict[int, float] = {}
    for k in range(ticks):
        number, at = planner.plan_time(memory, 0.1 * k)
        assert made.setdefault(number, at) == at and at <= 0.1 * k + 1e-9
    assert list(made) == list(range(len(made))) and len(made) == 4  # at 0, 1, 3 and 4 epochs
    spec, sps = policy.features.sightings, policy.seconds_per_step
    steps = round(0.1 * ticks / sps) + 1
    trained = epochs(np.asarray(memory.t), sps * np.arange(steps), spec.replan_steps, steps - 1)
    want = [sps * e for e in np.unique(trained) if sps * e <= 0.1 * (ticks - 1)]  # training's plan times
    assert list(made.values()) == pytest.approx(want, abs=1e-9)  # seen from t = 0: the same plans
    assert list(made.values()) == pytest.approx([0.0, every, 3 * every, 4 * every])  # none at 2: unseen
    # the decision is the policy's own at its plan's time, from any cell, until the next plan
    last, at = max(made.items())
    for xy in (np.array([-3.0, -3.0]), np.array([4.0, -2.0])):
        got = planner.decide(xy, memory, 0.1 * (ticks - 1))
        own = policy.decide(ROOM, xy, memory.sightings(), at)
        assert np.array_equal(got.waypoints, own.waypoints) and got.stop == own.stop
        assert got.p_exit == pytest.approx(own.p_exit, rel=1e-9, abs=1e-12)
    assert planner.state_key(memory, 0.1 * (ticks - 1)) == (last,)
