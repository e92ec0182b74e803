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
angles) and writes only actuator targets: the base is never moved kinematically. The arithmetic is on
plain floats: at 100 Hz numpy's per-call overhead on 4-leg arrays would cost more than the physics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from stages.validate_go1.go1_constants import (
    ABDUCTION_OFFSET,
    ACTUATOR_KP,
    FOOT_RADIUS,
    HIP_OFFSETS,
    JOINT_RANGES,
    LEG_SIDE,
)
from stages.validate_go1.ik import joint_angles, vertical_jacobian

__all__ = ["GaitController", "GaitParams", "Twist"]

Twist = tuple[float, float, float]  # (vx, vy, yaw rate) in the trunk's yaw frame

_PHASE_OFFSET = (0.0, 0.5, 0.5, 0.0)  # FR, FL, RR, RL: diagonal pairs trot together
_HIPS = [tuple(float(v) for v in row) for row in HIP_OFFSETS]
_SIDES = [float(s) for s in LEG_SIDE]
_LOW = [JOINT_RANGES[k][0] for k in ("hip", "thigh", "calf")]
_HIGH = [JOINT_RANGES[k][1] for k in ("hip", "thigh", "calf")]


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


@dataclass(frozen=True)
class Measurement:
    """What the controller reads each tick (trunk yaw frame, SI units)."""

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
        for k in range(3):
            want = min(p.max_cmd[k], max(-p.max_cmd[k], float(target[k])))
            step = p.max_accel[k] * p.control_dt
            cmd[k] += min(step, max(-step, want - cmd[k]))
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
            for k, err in enumerate((vx - m.vx, vy - m.vy, wz - m.yaw_rate)):
                cap = p.integral_cap[k]
                acc[k] = min(cap, max(-cap, acc[k] + err * dt))
            self.phase = (self.phase + dt / p.period) % 1.0
            if abs(vx) + abs(vy) + abs(wz) < 1e-3 and self.phase < dt / p.period:
                self.phase = 0.0  # command gone: stop at the end of a cycle, all feet down
        vsx, vsy = vx + p.velocity_ki * acc[0], vy + p.velocity_ki * acc[1]
        ws = wz + p.yaw_ki * acc[2]
        err_h = p.height - m.height
        self._height_offset = min(0.04, max(-0.04, self._height_offset + p.height_ki * err_h * dt))
        stance = self.stance_mask() if moving else [True] * 4
        half_stance = p.period * p.duty / 2.0
        targets: list[float] = []
        n_stance = max(sum(stance), 1)
        for i in range(4):
            foot, nom = self._feet[i], self._nominal[i]
            if stance[i]:
                foot[0] -= (vsx - ws * foot[1]) * dt
                foot[1] -= (vsy + ws * foot[0]) * dt
                foot[2] += (nom[2] - foot[2]) * 0.5
            else:
                if self._was_stance[i]:
                    self._liftoff[i] = list(foot)
                lo = self._liftoff[i]
                s = min(1.0, ((self.phase + _PHASE_OFFSET[i]) % 1.0 - p.duty) / (1.0 - p.duty))
                blend = s * s * (3.0 - 2.0 * s)
                tdx = nom[0] + (vx - wz * nom[1]) * half_stance + p.raibert_gain * (m.vx - vx)
                tdy = nom[1] + (vy + wz * nom[0]) * half_stance + p.raibert_gain * (m.vy - vy)
                foot[0] = lo[0] + (tdx - lo[0]) * blend
                foot[1] = lo[1] + (tdy - lo[1]) * blend
                foot[2] = nom[2] + p.clearance * math.sin(math.pi * s)
            self._was_stance[i] = stance[i]
            targets.extend(self._leg_targets(i, stance[i], n_stance, m))
        return targets

    def _leg_targets(self, i: int, in_stance: bool, n_stance: int, m: Measurement) -> tuple[float, ...]:
        p = self.params
        hip, foot, side = _HIPS[i], self._feet[i], _SIDES[i]
        z = foot[2] - hip[2]
        if in_stance:
            # A nose-down pitch (> 0) lengthens the front legs; a roll (> 0, left up) the right legs.
            z += p.tilt_gain * (-m.pitch * hip[0] + m.roll * hip[1]) - self._height_offset
        q = joint_angles(foot[0] - hip[0], foot[1] - hip[1], z, side)
        if in_stance:
            q1, q2, q3 = m.joints[3 * i : 3 * i + 3]
            jz = vertical_jacobian(q1, q2, q3, side)
            load = self._weight / n_stance / ACTUATOR_KP
            q = (q[0] - jz[0] * load, q[1] - jz[1] * load, q[2] - jz[2] * load)
        return tuple(min(_HIGH[k], max(_LOW[k], q[k])) for k in range(3))
