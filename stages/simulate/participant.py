"""Simulated participants: who they are (traits) and what they intend in each trial (a plan).

A participant's progress after ``n`` earlier trials is ``p(n) = 1 - exp(-n / learn_tau)`` (0 = first
trial, -> 1 with practice). Everything that makes an early trial worse shrinks with ``q = 1 - p``: how
far their perception and interpretation of the fly are off (depth gain, pulls toward the fly and the
arc's mean), detours, the chance of a mistake (following another fly first, stopping short), pauses,
hesitation, how long they watch before setting off. Traits make the individual differences, among them
how they see (field of view, noise, a depth gain that in the test block, without the walls' depth cues,
may be far off), how often they re-think where the centre is and from how close they stop re-thinking
(``commit_m``). The plan holds no belief: beliefs come from what the participant sees
(:mod:`stages.simulate.perception`, :mod:`stages.simulate.mind`); the goal only places the fly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from stages.simulate.perception import BeliefBias, Eyes

__all__ = ["Traits", "TrialContext", "TrialPlan", "plan_trial", "progress"]

Point = tuple[float, float]


@dataclass(frozen=True)
class Traits:
    """One participant's stable individual differences."""

    skill: float
    learn_tau: float
    heading_noise_deg: float
    turn_in_place_deg: float
    walk_turn_deg: float
    turn_anticipation: float
    pause_rate: float
    caution: float
    wander: float
    reaction_s: float
    tick_s: float
    coast_anticipation_m: float
    tolerance_m: float
    end_while_moving: float
    fov_half_deg: float
    bearing_sd_deg: float
    range_sd: float
    depth_gain: float
    open_depth_gain: float
    pull_latest: float
    pull_mean: float
    update_s: float
    commit_m: float
    watch_s: float
    memory_trust: float
    fog_m: float

    @classmethod
    def draw(cls, rng: np.random.Generator) -> Traits:
        """A random participant (the draw order is part of the simulator's reproducibility)."""
        skill = float(rng.beta(2.5, 2.5))
        return cls(
            skill=skill,
            learn_tau=float(np.exp(rng.normal(math.log(6.0), 0.35)) * (1.3 - 0.6 * skill)),
            heading_noise_deg=float(rng.uniform(1.5, 5.0)),
            turn_in_place_deg=float(rng.uniform(40.0, 90.0)),
            walk_turn_deg=float(rng.uniform(8.0, 18.0)),
            turn_anticipation=float(rng.uniform(0.2, 1.0)),
            pause_rate=float(rng.uniform(0.0, 0.25)),
            caution=float(rng.uniform(0.0, 1.0)),
            wander=float(rng.uniform(0.3, 1.4)),
            reaction_s=float(rng.uniform(0.1, 0.4)),
            tick_s=float(rng.uniform(0.06, 0.13)),
            coast_anticipation_m=float(rng.uniform(0.25, 0.6)),
            tolerance_m=float(rng.uniform(0.12, 0.4)),
            end_while_moving=float(rng.uniform(0.0, 1.0)),
            fov_half_deg=float(rng.uniform(38.0, 55.0)),
            bearing_sd_deg=float(rng.uniform(1.0, 4.0)),
            range_sd=float(rng.uniform(0.04, 0.15)),
            depth_gain=float(np.exp(rng.normal(0.0, 0.12))),
            # without the walls' depth cues (test block) some misjudge depth badly, mostly as farther away
            open_depth_gain=float(np.exp(rng.normal(0.2, 0.3))),
            pull_latest=float(rng.uniform(0.0, 0.45)),
            pull_mean=float(rng.uniform(0.0, 0.6)),
            update_s=float(rng.uniform(0.2, 1.2)),
            commit_m=float(rng.choice([rng.uniform(0.3, 1.5), rng.uniform(2.0, 6.0)], p=[0.6, 0.4])),
            watch_s=float(rng.uniform(0.0, 0.8)),
            memory_trust=float(rng.uniform(0.1, 0.8)),
            fog_m=float(rng.uniform(3.0, 7.0)),
        )


def progress(trials_done: int, tau: float) -> float:
    """``p(n) = 1 - exp(-n / tau)``."""
    return 1.0 - math.exp(-trials_done / tau)


@dataclass(frozen=True)
class TrialContext:
    """What the trial presents: start pose, goals, the active goal (it places the fly), the block's walls."""

    start: tuple[float, float, float]
    goals: tuple[Point, ...]
    goal_index: int
    trials_done: int
    fly_radius: float
    fly_speed: float
    start_time: float
    walls: bool
    novelty: float = 0.0
    half: float = 5.0
    fog: bool = False


@dataclass(frozen=True)
class TrialPlan:
    """A participant's intentions and ways of seeing for one trial (no belief: that comes from seeing)."""

    detours: tuple[tuple[float, float], ...]
    eyes: Eyes
    bias: BeliefBias
    watch_s: float
    update_s: float
    commit_m: float
    other_fly_first: bool
    stop_short_m: float
    reaction_s: float
    eager: bool
    scan_s: float
    scan_dir: int
    pause_hazard: float
    long_pause_share: float
    release_m: float
    tolerance_m: float
    hesitation_s: float
    end_while_moving: bool
    heading_noise_deg: float
    max_corrections: int


def _detours(q: float, traits: Traits, rng: np.random.Generator) -> list[tuple[float, float]]:
    """Early wandering: ``(u, side)`` points off the line start -> first target (``u`` along it, ``side``
    metres to its left), sorted by ``u``; a gentle bend when there is none."""
    points = [
        (float(rng.uniform(0.15, 0.85)), float(rng.normal(0.0, 2.2 * q + 0.4)))
        for _ in range(int(rng.poisson(traits.wander * 2.2 * q**1.5)))
    ]
    if not points:
        points.append((float(rng.uniform(0.35, 0.65)), float(rng.normal(0.0, 0.2 + 0.6 * q))))
    return sorted(points)


def _seeing(ctx: TrialContext, traits: Traits, q: float) -> tuple[Eyes, BeliefBias]:
    """Perception and interpretation at this point of learning; depth is calibrated with practice only
    where the walls give depth cues."""
    learn = 0.3 + 0.7 * q
    gain = 1.0 + (traits.depth_gain - 1.0) * learn if ctx.walls else traits.open_depth_gain
    eyes = Eyes(
        fov_half_deg=traits.fov_half_deg,
        fog_m=traits.fog_m if ctx.fog else 40.0,
        bearing_sd_deg=traits.bearing_sd_deg * (0.6 + 0.8 * q),
        range_sd=traits.range_sd * (0.6 + 0.8 * q),
        gain=gain,
    )
    bias = BeliefBias(
        pull_latest=traits.pull_latest * learn,
        pull_mean=traits.pull_mean * learn,
        memory_weight=traits.memory_trust * (1.0 - q) * (1.0 if ctx.walls else 0.5),
    )
    return eyes, bias


def plan_trial(ctx: TrialContext, traits: Traits, rng: np.random.Generator) -> TrialPlan:
    """Draw the intentions for one trial; ``q = 1 - p`` (plus the test block's novelty) is left to learn."""
    p = progress(ctx.trials_done, traits.learn_tau)
    q = min(1.0, 1.0 - p + ctx.novelty)
    p = 1.0 - q
    eyes, bias = _seeing(ctx, traits, q)
    scan_s = 0.0
    if rng.random() < 0.4 * q + 0.02:  # looks around for the fly before setting off
        scan_s = float(rng.uniform(0.2, 0.8) + 1.2 * q * rng.random())
    stop_short = float(rng.uniform(1.0, 2.5)) if rng.random() < 0.1 * q + 0.015 else 0.0
    return TrialPlan(
        detours=tuple(_detours(q, traits, rng)),
        eyes=eyes,
        bias=bias,
        watch_s=traits.watch_s * (0.3 + q),
        update_s=traits.update_s,
        commit_m=traits.commit_m,
        other_fly_first=len(ctx.goals) > 1 and ctx.walls and rng.random() < 0.25 * q + 0.02,
        stop_short_m=stop_short,
        reaction_s=traits.reaction_s * (1.0 + 1.5 * q) * float(rng.uniform(0.7, 1.3)),
        eager=rng.random() < p * (0.3 + 0.6 * traits.end_while_moving),
        scan_s=scan_s,
        scan_dir=int(rng.choice([-1, 1])),
        pause_hazard=traits.pause_rate * q**1.2 + 0.005,
        long_pause_share=1.0 - traits.caution,
        release_m=traits.coast_anticipation_m * p + 0.05,
        tolerance_m=traits.tolerance_m * (1.6 - 0.6 * p),
        hesitation_s=float(rng.uniform(0.0, 0.2) + 0.6 * q * rng.random()),
        end_while_moving=rng.random() < traits.end_while_moving * (0.3 + 0.7 * p),
        heading_noise_deg=traits.heading_noise_deg * (0.5 + q),
        max_corrections=int(rng.integers(1, 4)),
    )
