"""Simulated participants: who they are (traits) and what they intend in each trial (a plan).

A participant's progress after ``n`` earlier trials is ``p(n) = 1 - exp(-n / learn_tau)`` (0 = first
trial, -> 1 with practice). Everything that makes an early trial worse shrinks with ``1 - p``: the error of
the believed goal (a per-goal remembered bias ``b_g`` plus fresh noise), detours, the chance of a mistake
(walking to the fly instead of the centre of its circle, heading for the other goal first, stopping
short), pauses, hesitation and reaction time. Traits (skill, learning rate, steering noise, pause habits,
how early they let go of the key before the goal, whether they press "end" while still walking) make the
individual differences. The believed goal is where the participant stops: the centre of the fly's circle
as they estimate it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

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
    goal_bias: tuple[Point, ...]

    @classmethod
    def draw(cls, rng: np.random.Generator, n_goals: int) -> Traits:
        """A random participant; ``n_goals`` remembered-goal biases (metres, worse for low skill)."""
        skill = float(rng.beta(2.5, 2.5))
        bias_sd = 0.55 * (1.3 - skill)
        return cls(
            skill=skill,
            learn_tau=float(np.exp(rng.normal(math.log(8.0), 0.3)) * (1.3 - 0.6 * skill)),
            heading_noise_deg=float(rng.uniform(2.0, 6.0)),
            turn_in_place_deg=float(rng.uniform(35.0, 80.0)),
            walk_turn_deg=float(rng.uniform(8.0, 18.0)),
            turn_anticipation=float(rng.uniform(0.2, 1.0)),
            pause_rate=float(rng.uniform(0.1, 0.4)),
            caution=float(rng.uniform(0.0, 1.0)),
            wander=float(rng.uniform(0.6, 1.6)),
            reaction_s=float(rng.uniform(0.25, 0.6)),
            tick_s=float(rng.uniform(0.06, 0.13)),
            coast_anticipation_m=float(rng.uniform(0.25, 0.6)),
            tolerance_m=float(rng.uniform(0.12, 0.4)),
            end_while_moving=float(rng.uniform(0.0, 0.9)),
            goal_bias=tuple((float(a), float(b)) for a, b in rng.normal(0.0, bias_sd, (n_goals, 2))),
        )


def progress(trials_done: int, tau: float) -> float:
    """``p(n) = 1 - exp(-n / tau)``."""
    return 1.0 - math.exp(-trials_done / tau)


@dataclass(frozen=True)
class TrialContext:
    """What the trial presents: start pose, goals, the true active goal, the block's fly and walls."""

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


@dataclass(frozen=True)
class TrialPlan:
    """A participant's intentions for one trial (the controller turns them into key presses)."""

    waypoints: tuple[Point, ...]
    belief_far: Point
    belief_near: Point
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


def _inside(p: Point, half: float, margin: float) -> Point:
    lim = half - margin
    return (min(lim, max(-lim, p[0])), min(lim, max(-lim, p[1])))


def _detours(
    ctx: TrialContext, belief: Point, q: float, traits: Traits, rng: np.random.Generator
) -> list[Point]:
    """Early wandering: points off the line start -> belief, and a gentle bend in later trials."""
    sx, sz = ctx.start[0], ctx.start[1]
    dx, dz = belief[0] - sx, belief[1] - sz
    length = math.hypot(dx, dz) or 1.0
    ux, uz = dx / length, dz / length
    points: list[tuple[float, Point]] = []
    for _ in range(int(rng.poisson(traits.wander * 2.2 * q**1.5))):
        u = float(rng.uniform(0.15, 0.85))
        side = float(rng.normal(0.0, 2.2 * q + 0.4))
        points.append((u, (sx + u * dx - uz * side, sz + u * dz + ux * side)))
    if not points and length > 3.0:
        u = float(rng.uniform(0.35, 0.65))
        side = float(rng.normal(0.0, 0.25 + 0.6 * q))
        points.append((u, (sx + u * dx - uz * side, sz + u * dz + ux * side)))
    return [_inside(p, ctx.half, 0.8) for _, p in sorted(points)]


def _beliefs(ctx: TrialContext, traits: Traits, q: float, rng: np.random.Generator) -> tuple[Point, Point]:
    """Where the participant believes the goal is, seen from afar and from within 2 m.

    ``belief = goal + b_g * (q + 0.2) + N(0, sigma^2)`` with ``sigma = (0.08 + 0.55 q)(1.3 - skill)
    sqrt(r / 0.75)`` (a wider fly circle is harder to read); with probability ``0.35 q`` it is pulled
    toward where the fly is at the start (``x = cos(t * fly_speed) * r``, ``z = sin(t * fly_speed) * r``
    around the goal). From afar the error is up to 1.6 times larger.
    """
    gx, gz = ctx.goals[ctx.goal_index]
    scale = (1.3 - traits.skill) * math.sqrt(ctx.fly_radius / 0.75)
    bx, bz = traits.goal_bias[ctx.goal_index]
    noise = (0.08 + 0.55 * q) * scale
    err = (bx * (q + 0.2) + rng.normal(0.0, noise), bz * (q + 0.2) + rng.normal(0.0, noise))
    if rng.random() < 0.35 * q:  # walks to where the fly is instead of the centre of its circle
        t = ctx.start_time + traits.reaction_s
        lam = float(rng.uniform(0.5, 1.0))
        fx, fz = math.cos(t * ctx.fly_speed) * ctx.fly_radius, math.sin(t * ctx.fly_speed) * ctx.fly_radius
        err = (err[0] + lam * fx, err[1] + lam * fz)
    margin = _margin(ctx)
    near = _inside((gx + err[0], gz + err[1]), ctx.half, margin)
    refine = float(rng.uniform(1.0, 1.6))
    return near, _inside((gx + err[0] * refine, gz + err[1] * refine), ctx.half, margin)


def _margin(ctx: TrialContext) -> float:
    """With walls nobody believes the goal lies beyond them; without, beliefs may leave the room a little."""
    return 0.4 if ctx.walls else -1.0


def _mistakes(
    ctx: TrialContext,
    q: float,
    waypoints: list[Point],
    beliefs: tuple[Point, Point],
    rng: np.random.Generator,
) -> tuple[list[Point], Point, Point]:
    """Heading for the other goal first (``0.25 q + 0.02``), stopping short (``0.1 q + 0.015``).

    ``beliefs`` is ``(near, far)``; stopping short means believing the goal 1-2.5 m nearer to the start.
    """
    near, far = beliefs
    if len(ctx.goals) > 1 and rng.random() < 0.25 * q + 0.02:
        other = ctx.goals[1 - ctx.goal_index] if len(ctx.goals) == 2 else ctx.goals[0]
        waypoints = [(other[0] + rng.normal(0, 0.4), other[1] + rng.normal(0, 0.4)), *waypoints[-1:]]
    if rng.random() < 0.1 * q + 0.015:
        sx, sz = ctx.start[0], ctx.start[1]
        d = math.hypot(near[0] - sx, near[1] - sz) or 1.0
        short = float(rng.uniform(1.0, 2.5))
        near = (near[0] - (near[0] - sx) / d * short, near[1] - (near[1] - sz) / d * short)
        far = near = _inside(near, ctx.half, _margin(ctx))
    return waypoints, near, far


def plan_trial(ctx: TrialContext, traits: Traits, rng: np.random.Generator) -> TrialPlan:
    """Draw the intentions for one trial; ``q = 1 - p`` (plus the test block's novelty) is left to learn."""
    p = progress(ctx.trials_done, traits.learn_tau)
    q = min(1.0, 1.0 - p + ctx.novelty)
    p = 1.0 - q
    belief_near, belief_far = _beliefs(ctx, traits, q, rng)
    waypoints = _detours(ctx, belief_far, q, traits, rng)
    waypoints, belief_near, belief_far = _mistakes(ctx, q, waypoints, (belief_near, belief_far), rng)
    scan_s = 0.0
    if rng.random() < 0.7 * q + 0.05:  # looks around for the fly before setting off
        scan_s = float(rng.uniform(0.3, 1.0) + 1.5 * q * rng.random())
    return TrialPlan(
        waypoints=tuple(waypoints),
        belief_far=belief_far,
        belief_near=belief_near,
        reaction_s=traits.reaction_s * (1.0 + 2.0 * q) * float(rng.uniform(0.7, 1.3)),
        eager=rng.random() < 0.5 * p * traits.end_while_moving,
        scan_s=scan_s,
        scan_dir=int(rng.choice([-1, 1])),
        pause_hazard=traits.pause_rate * q**1.2 + 0.01,
        long_pause_share=1.0 - traits.caution,
        release_m=traits.coast_anticipation_m * p + 0.05,
        tolerance_m=traits.tolerance_m * (1.6 - 0.6 * p),
        hesitation_s=float(rng.uniform(0.05, 0.3) + 1.0 * q * rng.random()),
        end_while_moving=rng.random() < traits.end_while_moving * (0.3 + 0.7 * p),
        heading_noise_deg=traits.heading_noise_deg * (0.5 + q),
        max_corrections=int(rng.integers(1, 4)),
    )
