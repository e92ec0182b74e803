"""A trot gait controller that tracks planar velocity commands ``(vx, vy, yaw_rate)`` on the Go1.

Every control tick (100 Hz; the physics runs at the model's 2 ms step in between):

1. The command is clipped to :class:`GaitParams` limits and rate-limited (``|dv| <= accel * dt``).
2. The phase advances; diagonal pairs FR+RL and FL+RR alternate stance and swing (``period``, ``duty``).
3. Stance feet move in the trunk's yaw frame opposite to the body twist, ``dp/dt = -(v_s + w_s x p)``,
   where ``v_s = v_cmd + k_i * integral(v_cmd - v_meas)`` and likewise ``w_s`` (velocity feedback).
4. Swing feet follow a raised smooth-step from lift-off to a Raibert touchdown point,
   ``p_td = p_nom + (v_cmd + w x p_nom) * T_stance / 2 + k_r * (v_meas - v_cmd)``.
5. Feet become joint targets by analytic IK (:mod:`stages.validate_go1.ik`). Each stance leg adds the
   torque carrying its share of the weight, ``tau = -J^T f`` with ``f = (0, 0, m g / n_stance)``, as the
   position offset ``tau / kp`` (the actuators are position servos, ``force = kp (ctrl - q)``). Roll and
   pitch are levelled, and the trunk height held, by lengthening or shortening the stance legs.

The controller reads only what a real robot estimates (base velocity, yaw rate, attitude, height, joint
angles) and writes only actuator targets: the base is never moved kinematically.

The arithmetic is on plain floats, with :mod:`stages.validate_go1.ik`'s formulas written out in one pass
over the legs (the same operations in the same order as ``joint_angles`` and ``vertical_jacobian``, so the
same numbers): a numpy call on four legs' arrays costs 0.5-1.2 us, a float operation 0.015 us, and
``ik.legs_ik`` on the four legs' (4, 3) array took 52 us against 12 us for four ``joint_angles`` calls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

from stages.validate_go1.go1_constants import (
    ABDUCTION_OFFSET,
    ACTUATOR_KP,
    CALF_LENGTH,
    FOOT_RADIUS,
    HIP_OFFSETS,
    JOINT_RANGES,
    LEG_SIDE,
    THIGH_LENGTH,
)

__all__ = ["GaitController", "GaitParams", "Twist"]

Twist = tuple[float, float, float]  # (vx, vy, yaw rate) in the trunk's yaw frame

_PHASE_OFFSET = (0.0, 0.5, 0.5, 0.0)  # FR, FL, RR, RL: diagonal pairs trot together
_HIPS = [tuple(float(v) for v in row) for row in HIP_OFFSETS]
_SIDES = [float(s) for s in LEG_SIDE]
_LOW = [JOINT_RANGES[k][0] for k in ("hip", "thigh", "calf")]
_HIGH = [JOINT_RANGES[k][1] for k in ("hip", "thigh", "calf")]
_L1, _L2 = THIGH_LENGTH, CALF_LENGTH
_REACH = _L1 + _L2 - 1e-3  # ik's workspace clamp


class _Leg(NamedTuple):
    """One leg's constants: its index, phase offset, hip (x, y, z) in the trunk frame, the signed abduction
    offset ``d``, ``d^2`` and the IK's floor of ``r^2``, ``d^2 + 1e-6`` (``ik.joint_angles``)."""

    i: int
    off: float
    hx: float
    hy: float
    hz: float
    d: float
    dd: float
    r2_min: float


_LEGS = [
    _Leg(i, _PHASE_OFFSET[i], _HIPS[i][0], _HIPS[i][1], _HIPS[i][2], d, d * d, d * d + 1e-6)
    for i, d in enumerate(s * ABDUCTION_OFFSET for s in _SIDES)
]


def _clip(v: float, limit: float) -> float:
    """``min(limit, max(-limit, v))``."""
    return limit if v > limit else -limit if v < -limit else v


@dataclass(frozen=True)
class GaitParams:
    """Gait and command-shaping settings (SI units)."""

    period: float = 0.4  # s, one full trot cycle
    duty: float = 0.5  # stance fraction of the cycle
    control_dt: float = 0.01  # s, gait update interval
    height: float = 0.28  # m, desired trunk height above the floor
    clearance: float = 0.07  # m, swing foot lift
    max_cmd: Twist = (0.6, 0.3, 1.0)  # |vx|, |vy| (m/s), |yaw rate| (rad/s)
    max_accel: Twist = (1.0, 1.0, 2.0)  # rate limits, per second
    raibert_gain: float = 0.05  # s, touchdown shift per m/s of velocity error
    velocity_ki: float = 1.0  # 1/s, integral gain of the stance-velocity feedback
    yaw_ki: float = 2.0  # 1/s, integral gain of the yaw-rate feedback
    height_ki: float = 2.0  # 1/s, integral gain of the trunk-height feedback
    tilt_gain: float = 0.3  # leg-length change per rad of tilt per m of lever arm (see docs/GO1.md)
    integral_cap: Twist = (0.15, 0.15, 0.4)  # anti-windup bounds of the three integrals
    mass: float = 12.74  # kg, whole robot (Menagerie's: trunk 5.204 + 4 legs)

    def __post_init__(self) -> None:
        if not 0.2 <= self.duty <= 0.8:
            msg = f"gait duty {self.duty} must lie in [0.2, 0.8]"
            raise ValueError(msg)
        if self.period <= 4 * self.control_dt:
            msg = f"gait period {self.period} s is too short for control_dt {self.control_dt} s"
            raise ValueError(msg)


class Measurement(NamedTuple):
    """What the controller reads each tick (trunk yaw frame, SI units; a tuple: made 100 times a second)."""

    vx: float
    vy: float
    yaw_rate: float
    roll: float
    pitch: float
    height: float
    joints: list[float]  # 12 joint angles, legs FR, FL, RR, RL


@dataclass
class GaitController:
    """Stateful trot controller; call :meth:`step` every ``params.control_dt`` seconds."""

    params: GaitParams = field(default_factory=GaitParams)
    phase: float = field(init=False, default=0.0)  # state, not settings: reset() owns them
    command: list[float] = field(init=False, default_factory=lambda: [0.0, 0.0, 0.0])

    def __post_init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        """Back to standing at the nominal stance with a zero command (the state only; ``params`` is kept)."""
        p = self.params
        self.phase = 0.0
        self.command = [0.0, 0.0, 0.0]
        self._integral = [0.0, 0.0, 0.0]  # vx, vy, yaw rate
        self._height_offset = 0.0
        z = -(p.height - FOOT_RADIUS)
        self._nominal = [(h[0], h[1] + s * ABDUCTION_OFFSET, z) for h, s in zip(_HIPS, _SIDES, strict=True)]
        self._feet = [list(n) for n in self._nominal]
        self._liftoff = [list(n) for n in self._nominal]
        self._was_stance = [True] * 4
        self._weight = p.mass * 9.81

    def _shape(self, target: Twist) -> list[float]:
        p, cmd = self.params, self.command
        (mx, my, mw), (ax, ay, aw), dt = p.max_cmd, p.max_accel, p.control_dt
        cmd[0] += _clip(_clip(float(target[0]), mx) - cmd[0], ax * dt)
        cmd[1] += _clip(_clip(float(target[1]), my) - cmd[1], ay * dt)
        cmd[2] += _clip(_clip(float(target[2]), mw) - cmd[2], aw * dt)
        return cmd

    def stance_mask(self) -> list[bool]:
        """Which legs (FR, FL, RR, RL) are in stance at the current phase."""
        duty = self.params.duty
        return [(self.phase + off) % 1.0 < duty for off in _PHASE_OFFSET]

    def step(self, target: Twist, m: Measurement) -> list[float]:
        """Joint position targets (12 floats, legs FR, FL, RR, RL) for the next tick."""
        p = self.params
        dt = p.control_dt
        vx, vy, wz = self._shape(target)
        moving = abs(vx) + abs(vy) + abs(wz) > 1e-3 or abs(m.vx) + abs(m.vy) > 0.05 or self.phase != 0.0
        acc = self._integral
        if moving:
            cap = p.integral_cap
            acc[0] = _clip(acc[0] + (vx - m.vx) * dt, cap[0])
            acc[1] = _clip(acc[1] + (vy - m.vy) * dt, cap[1])
            acc[2] = _clip(acc[2] + (wz - m.yaw_rate) * dt, cap[2])
            self.phase = (self.phase + dt / p.period) % 1.0
            if abs(vx) + abs(vy) + abs(wz) < 1e-3 and self.phase < dt / p.period:
                self.phase = 0.0  # command gone: stop at the end of a cycle, all feet down
        vsx, vsy = vx + p.velocity_ki * acc[0], vy + p.velocity_ki * acc[1]
        ws = wz + p.yaw_ki * acc[2]
        err_h = p.height - m.height
        self._height_offset = _clip(self._height_offset + p.height_ki * err_h * dt, 0.04)
        duty = p.duty
        stance = [(self.phase + off) % 1.0 < duty for off in _PHASE_OFFSET] if moving else [True] * 4
        self._move_feet(stance, (vx, vy, wz), (vsx, vsy, ws), m)
        return self._joint_targets(stance, m)

    def _move_feet(self, stance: list[bool], cmd: Twist, twist: Twist, m: Measurement) -> None:
        """Stance feet against the body twist ``twist``, swing feet towards their touchdown (module doc)."""
        p = self.params
        dt, phase, duty = p.control_dt, self.phase, p.duty
        vx, vy, wz = cmd
        vsx, vsy, ws = twist
        half_stance = p.period * duty / 2.0
        shift_x, shift_y = p.raibert_gain * (m.vx - vx), p.raibert_gain * (m.vy - vy)
        was = self._was_stance
        for leg in _LEGS:
            i = leg.i
            foot, nom, in_stance = self._feet[i], self._nominal[i], stance[i]
            if in_stance:
                foot[0] -= (vsx - ws * foot[1]) * dt
                foot[1] -= (vsy + ws * foot[0]) * dt
                foot[2] += (nom[2] - foot[2]) * 0.5
            else:
                if was[i]:
                    self._liftoff[i] = list(foot)
                lo = self._liftoff[i]
                s = ((phase + leg.off) % 1.0 - duty) / (1.0 - duty)
                s = 1.0 if s > 1.0 else s
                blend = s * s * (3.0 - 2.0 * s)
                tdx = nom[0] + (vx - wz * nom[1]) * half_stance + shift_x
                tdy = nom[1] + (vy + wz * nom[0]) * half_stance + shift_y
                foot[0] = lo[0] + (tdx - lo[0]) * blend
                foot[1] = lo[1] + (tdy - lo[1]) * blend
                foot[2] = nom[2] + p.clearance * math.sin(math.pi * s)
            was[i] = in_stance

    def _joint_targets(self, stance: list[bool], m: Measurement) -> list[float]:
        """``ik.joint_angles`` at each foot (a stance leg's z levelled), plus a stance leg's weight share
        (``ik.vertical_jacobian`` at the measured joints times ``m g / n / kp``), clamped to the ranges."""
        p = self.params
        tilt, pitch, roll, offset = p.tilt_gain, m.pitch, m.roll, self._height_offset
        load = self._weight / max(sum(stance), 1) / ACTUATOR_KP
        joints, feet = m.joints, self._feet
        # local names: this runs 400 times a simulated second
        sqrt, atan2, hypot, acos, sin, cos, pi = (
            math.sqrt,
            math.atan2,
            math.hypot,
            math.acos,
            math.sin,
            math.cos,
            math.pi,
        )
        l1, l2, reach, l11, l22, l12 = _L1, _L2, _REACH, _L1 * _L1, _L2 * _L2, 2.0 * _L1 * _L2
        (lo1, lo2, lo3), (hi1, hi2, hi3) = _LOW, _HIGH
        targets: list[float] = []
        for i, _, hx, hy, hz, d, dd, r2_min in _LEGS:
            foot, in_stance = feet[i], stance[i]
            px, py, pz = foot[0] - hx, foot[1] - hy, foot[2] - hz
            if in_stance:
                # A nose-down pitch (> 0) lengthens the front legs; a roll (> 0, left up) the right legs.
                pz += tilt * (-pitch * hx + roll * hy) - offset
            r2 = py * py + pz * pz
            zl = -sqrt((r2 if r2 > r2_min else r2_min) - dd)
            q1 = atan2(pz, py) - atan2(zl, d)
            q1 = (q1 + pi) % (2.0 * pi) - pi
            length = hypot(px, zl)
            scale = reach / (length if length > 1e-9 else 1e-9)
            scale = 1.0 if scale > 1.0 else scale
            a, b = -px * scale, -zl * scale
            cos_knee = (a * a + b * b - l11 - l22) / l12
            q3 = -acos(1.0 if cos_knee > 1.0 else -1.0 if cos_knee < -1.0 else cos_knee)
            q2 = atan2(a, b) - atan2(l2 * sin(q3), l1 + l2 * cos(q3))
            if in_stance:
                j1, j2, j3 = joints[3 * i : 3 * i + 3]
                s23 = sin(j2 + j3)
                x = -l1 * sin(j2) - l2 * s23
                z = -l1 * cos(j2) - l2 * cos(j2 + j3)
                c1, s1 = cos(j1), sin(j1)
                q1 -= (d * c1 - z * s1) * load
                q2 -= -c1 * x * load
                q3 -= c1 * l2 * s23 * load
            targets.append(hi1 if q1 > hi1 else lo1 if q1 < lo1 else q1)
            targets.append(hi2 if q2 > hi2 else lo2 if q2 < lo2 else q2)
            targets.append(hi3 if q3 > hi3 else lo3 if q3 < lo3 else q3)
        return targets
