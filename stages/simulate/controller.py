"""A participant's hands on the keyboard: a trial plan turned into key presses, decided at a human rate.

The controller is called every ``tick`` (about 60-130 ms, each participant's own) with the current body
state and returns the keys to hold until the next call: ``forward`` (0/1), ``turn`` (-1/0/+1, + turns
clockwise) and ``end`` (press the end button). Steering follows keyboard habits: with a large heading error
the participant stops and turns on the spot; with a small one they walk and correct; they let go of the
turn key a little early to allow for the axis running down (``turn_anticipation``). Perceived bearing carries
an Ornstein-Uhlenbeck heading noise (time constant 1 s), which makes paths wave. Phases: ``react`` ->
``scan`` (look around for the fly) -> ``nav`` (waypoints, then the believed goal; random pauses, some of
them to look around) -> ``settle`` (key released, coasting to a stop) -> ``correct`` (turn and tap toward the
believed goal, at most ``max_corrections`` times) -> ``hesitate`` -> end. The believed goal is not the
controller's: :class:`~stages.simulate.mind.Mind` hands it over at every tick (:meth:`Controller.retarget`);
the scan lasts until there is something to go for, and the plan's detours are laid out on the line from
where the participant sets off to their first belief.
"""

from __future__ import annotations

import math

import numpy as np

from stages.simulate.motion import Body
from stages.simulate.participant import Point, Traits, TrialPlan

__all__ = ["Controller", "Keys"]

Keys = tuple[int, int, bool]
_COAST_TURN_DEG = 14.0  # rotation still to come when the turn key is released at full axis (85 deg/s, 3/s)


def _bearing(body: Body, target: Point) -> tuple[float, float]:
    """Distance to ``target`` and the heading error in degrees (-180, 180]."""
    dx, dz = target[0] - body.x, target[1] - body.z
    err = (math.degrees(math.atan2(dx, dz)) - body.yaw + 180.0) % 360.0 - 180.0
    return math.hypot(dx, dz), err


class Controller:
    """Key presses of one participant in one trial (stateful; deterministic for its ``rng``)."""

    def __init__(
        self, plan: TrialPlan, traits: Traits, t0: float, rng: np.random.Generator, half: float = 5.0
    ) -> None:
        self.plan, self.traits, self.rng = plan, traits, rng
        self.half = half  # half the room's width: detours stay 0.8 m inside the walls
        self.targets: list[Point] = []
        self.belief: Point | None = None
        self.ready = False
        self.provisional = False
        self.laid_out = False
        self.phase = "react"
        self.until = t0 + plan.reaction_s
        self.noise = 0.0
        self.corrections = 0
        self.look = 0
        self.last_pos = (math.inf, math.inf)
        self.last_check = t0
        self.final_since: float | None = None

    # -- helpers ---------------------------------------------------------------------------------------
    def retarget(self, belief: Point | None, ready: bool, body: Body, provisional: bool = False) -> None:
        """The participant's current belief (None: nothing yet), whether they would set off now, and whether
        it is only a place to look from (``provisional``: walked to, never stopped at)."""
        self.belief, self.ready, self.provisional = belief, ready, provisional
        if belief is not None and ready and not self.laid_out:
            self.laid_out = True
            dx, dz = belief[0] - body.x, belief[1] - body.z
            length = math.hypot(dx, dz) or 1.0
            ux, uz = dx / length, dz / length
            lim = self.half - 0.8
            for u, side in self.plan.detours if length > 2.5 else ():
                px, pz = body.x + u * dx - uz * side, body.z + u * dz + ux * side
                self.targets.append((min(lim, max(-lim, px)), min(lim, max(-lim, pz))))

    def _goal(self, body: Body) -> Point:
        if self.belief is None:
            return body.x, body.z
        if self.plan.stop_short_m <= 0.0:
            return self.belief
        bx, bz = self.belief  # stopping short: the believed goal seems nearer than it is
        d = math.hypot(bx - body.x, bz - body.z)
        short = min(self.plan.stop_short_m, 0.8 * d)
        return (bx - (bx - body.x) / d * short, bz - (bz - body.z) / d * short) if d > 0 else (bx, bz)

    def _steer(self, body: Body, err: float, dist: float, walk: int) -> Keys:
        tr = self.traits
        err += self.noise
        # near the target a walking turn (radius ~1.35 m at 2 m/s) would circle it: stop and turn instead
        if abs(err) > min(tr.turn_in_place_deg, max(10.0, 35.0 * dist)):
            return 0, (1 if err > 0 else -1), False
        release = tr.walk_turn_deg * 0.5 + _COAST_TURN_DEG * abs(body.axis_h) * tr.turn_anticipation
        turning = body.axis_h != 0.0 and abs(err) > release
        if abs(err) > tr.walk_turn_deg or turning:
            return walk, (1 if err > 0 else -1), False
        return walk, 0, False

    def _set(self, phase: str, t: float, duration: float = 0.0) -> None:
        self.phase, self.until = phase, t + duration

    # -- the decision ----------------------------------------------------------------------------------
    def decide(self, t: float, body: Body) -> Keys:
        """Keys to hold from ``t`` until the next tick."""
        plan, rng = self.plan, self.rng
        decay = math.exp(-self.traits.tick_s)
        self.noise = self.noise * decay + plan.heading_noise_deg * math.sqrt(1 - decay * decay) * rng.normal()
        if self.phase == "react":
            if t < self.until:
                return (1 if plan.eager else 0), 0, False
            self._set("scan", t, plan.scan_s)
        if self.phase == "scan":
            if t < self.until or not self.ready:
                return 0, plan.scan_dir, False
            self._set("nav", t)
        if self.phase == "pause":
            if t < self.until:
                return 0, self.look, False
            self._set("nav", t)
        if self.phase == "nav":
            return self._nav(t, body)
        if self.phase in {"settle", "tap"}:
            return self._stopping(t, body)
        if self.phase == "correct":
            return self._correct(t, body)
        if self.phase == "hesitate" and t < self.until:
            return 0, 0, False
        return 0, 0, True

    def _stopping(self, t: float, body: Body) -> Keys:
        """``settle``: coast to a stop, then decide; ``tap``: a short press toward the believed goal."""
        if self.phase == "tap":
            if t < self.until:
                return 1, 0, False
            self._set("settle", t)
            return 0, 0, False
        if body.axis_v != 0.0:
            return 0, 0, False
        return self._after_stop(t, body)

    def _nav(self, t: float, body: Body) -> Keys:
        plan, rng = self.plan, self.rng
        final = not self.targets
        if final and self.belief is None:  # the belief was dropped: stop and look for the fly again
            self._set("scan", t)
            return 0, plan.scan_dir, False
        target = self._goal(body) if final else self.targets[0]
        dist, err = _bearing(body, target)
        if not final and dist < 0.8:
            self.targets.pop(0)
            return self._nav(t, body)
        if final and self.provisional:  # only a place to look from: walk on, look around once there
            return (0, plan.scan_dir, False) if dist < 0.8 else self._steer(body, err, dist, 1)
        if final and plan.end_while_moving and dist < plan.tolerance_m:
            return (1 if body.axis_v > 0 else 0), 0, True
        if final and self.final_since is None:
            self.final_since = t
        overdue = final and self.final_since is not None and t - self.final_since > 12.0
        if final and (dist < plan.release_m + 0.4 * plan.tolerance_m or overdue):
            self._set("settle", t)
            return 0, 0, False
        if t - self.last_check > 0.6:  # stuck on a wall: step back into the room
            if math.hypot(body.x - self.last_pos[0], body.z - self.last_pos[1]) < 0.05 and body.axis_v > 0.5:
                self.targets.insert(0, (body.x * 0.6, body.z * 0.6))
            self.last_pos, self.last_check = (body.x, body.z), t
        if (not final or dist > 2.0) and rng.random() < plan.pause_hazard * self.traits.tick_s:
            if rng.random() < plan.long_pause_share:
                self.look = int(rng.choice([-1, 0, 1]))
                self._set("pause", t, float(rng.uniform(0.5, 2.0)))
            else:
                self.look = 0
                self._set("pause", t, float(rng.uniform(0.15, 0.5)))
            return 0, self.look, False
        return self._steer(body, err, dist, 1)

    def _after_stop(self, t: float, body: Body) -> Keys:
        if self.belief is None:  # the belief was dropped (nothing where they looked): look again
            self._set("scan", t)
            return 0, 0, False
        dist, _ = _bearing(body, self._goal(body))
        if dist <= self.plan.tolerance_m or self.corrections >= self.plan.max_corrections:
            self._set("hesitate", t, self.plan.hesitation_s)
            return 0, 0, False
        self.corrections += 1
        self._set("nav" if dist > 2.5 else "correct", t)
        return 0, 0, False

    def _correct(self, t: float, body: Body) -> Keys:
        dist, err = _bearing(body, self._goal(body))
        if abs(err) > 12.0 or body.axis_h != 0.0:
            keys = self._steer(body, err - self.noise, dist, 0)
            return 0, keys[1], False
        tap = min(0.35, max(0.05, 0.04 + 0.2 * dist))
        self._set("tap", t, tap)
        return 1, 0, False
