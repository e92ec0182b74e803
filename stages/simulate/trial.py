"""One trial, frame by frame: the controller's keys through DeFINE's locomotion, logged like DeFINE.

Frame ``k`` happens at application time ``t_k``. Its ``Update`` applies the keys decided at the latest
controller tick, moves the body (:func:`stages.simulate.motion.step_body`) and, on the frame the end button
is pressed (or 120 s have passed), ends the trial: that frame's motion counts for the final distance but
not for the movement file or the path length, as in DeFINE (the tracker writes in ``LateUpdate``, the path
length accumulates at the start of the next ``Update``). Row 0 is the start frame at the start pose. In
training the start block pushes the player out by 8-15 cm on the first frame. At every controller tick the
participant's :class:`~stages.simulate.mind.Mind` looks at the fly (DeFINE's motion,
:mod:`stages.common.nav.stimulus`) and hands its belief to the controller.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from stages.common.nav.stimulus import FlyPath
from stages.simulate.controller import Controller
from stages.simulate.mind import Mind
from stages.simulate.motion import Body, FrameClock, Locomotion, step_body
from stages.simulate.participant import Point, Traits, TrialContext, plan_trial
from stages.simulate.perception import Memory
from stages.simulate.strategy import Strategy

__all__ = ["TrialTrack", "run_trial"]

_CHUNK = 512


@dataclass(frozen=True)
class TrialTrack:
    """The logged frames of one trial and how it ended."""

    t: np.ndarray
    x: np.ndarray
    z: np.ndarray
    yaw: np.ndarray
    end_time: float
    end_x: float
    end_z: float
    belief: Point | None
    observations: int
    centre: Point | None = None
    decided_at: Point | None = None
    first_seen: float | None = None


def run_trial(
    ctx: TrialContext,
    traits: Traits,
    rng: np.random.Generator,
    *,
    clock: FrameClock,
    loco: Locomotion,
    trial_time: float,
    start_block: bool,
    flies: tuple[FlyPath, ...],
    own: int,
    memory: Memory,
    strategy: Strategy | None = None,
) -> TrialTrack:
    """Simulate one trial from ``ctx.start_time``; deterministic for ``rng``. ``flies`` are the flies in
    the room, ``own`` the index of the one the participant goes for (another may be followed first).
    The track ends with the final target (``belief``), the believed centre, where the participant last
    re-thought and when they first saw their own fly (what the ground truth's strategy point needs)."""
    plan = plan_trial(ctx, traits, rng)
    other = (own + 1) % len(flies)
    follow = (other, own) if plan.other_fly_first and len(flies) > 1 else (own,)
    ctrl = Controller(plan, traits, ctx.start_time, rng, half=ctx.half)
    mind = Mind(
        plan,
        flies=flies,
        follow=follow,
        memory=memory,
        t0=ctx.start_time,
        rng=rng,
        half=ctx.half,
        strategy=strategy,
    )
    body = Body(float(ctx.start[0]), float(ctx.start[1]), float(ctx.start[2]) % 360.0)
    wall = ctx.half if ctx.walls else None
    t = ctx.start_time
    ts, xs, zs, yaws = [t], [body.x], [body.z], [body.yaw]
    fwd, turn, end = 0, 0, False
    next_tick = t
    dts: list[float] = []
    first = True
    while True:
        if not dts:
            dts = clock.intervals(_CHUNK, rng).tolist()[::-1]
        dt = dts.pop()
        t += dt
        if t >= next_tick:
            ctrl.retarget(mind.update(t, body), mind.ready(t), body, mind.provisional)
            fwd, turn, end = ctrl.decide(t, body)
            next_tick = t + traits.tick_s * float(rng.uniform(0.8, 1.25))
        if first and start_block:
            push = float(rng.uniform(0.08, 0.145))
            body.x += math.sin(math.radians(body.yaw)) * push
            body.z += math.cos(math.radians(body.yaw)) * push
        first = False
        step_body(body, fwd, turn, dt, loco=loco, wall_half=wall)
        if end or t - ctx.start_time >= trial_time:
            break
        ts.append(t)
        xs.append(body.x)
        zs.append(body.z)
        yaws.append(body.yaw)
    arrays = (np.array(ts), np.array(xs), np.array(zs), np.array(yaws))
    mine = len(mind.follow) == 1  # the participant got to their own fly
    return TrialTrack(
        *arrays,
        t,
        body.x,
        body.z,
        mind.belief,
        len(mind.seen[own][0]),
        centre=mind.centre if mine else None,
        decided_at=mind.decided_at if mine else None,
        first_seen=mind.first_seen_at[own],
    )
