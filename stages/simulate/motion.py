"""Keyboard locomotion as DeFINE integrates it, one rendered frame at a time, at irregular frame times.

Per frame ``k`` with ``dt_k = t_k - t_(k-1)`` (``Time.deltaTime``):

- Unity's input axes move toward the pressed key's direction at ``sensitivity`` per second (snapping to 0
  when the key reverses) and back to 0 at ``gravity`` per second (Input Manager defaults: 3 and 3).
- ``KeyboardLocomotion``: ``yaw += rotation_speed * axis_h * dt`` (degrees, clockwise from +z) and
  ``v = clip(speed * axis_v * max_forward_speed, +-max_forward_speed)``; ``CharacterController.SimpleMove``
  moves ``v * dt`` along ``(sin yaw, cos yaw)`` in ``(x, z)`` and slides along walls (the body, radius
  ``body_radius``, stays ``body_radius`` inside them).

Frame intervals come from a per-machine :class:`FrameClock`: a base interval with jitter, dropped frames
(twice the interval) and rare hitches.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Body", "FrameClock", "Locomotion", "step_axis", "step_body"]


@dataclass(frozen=True)
class Locomotion:
    """DeFINE's keyboard locomotion constants (locomotionSettings, environmentSettings, Unity defaults)."""

    speed: float = 3.0
    max_forward_speed: float = 2.0
    rotation_speed: float = 85.0
    sensitivity: float = 3.0
    gravity: float = 3.0
    body_radius: float = 0.3


@dataclass(frozen=True)
class FrameClock:
    """Rendering cadence of one lab machine: ``base_dt`` seconds per frame, with irregularities."""

    base_dt: float
    jitter: float = 0.04
    drop_prob: float = 0.01
    hitch_prob: float = 0.002

    @classmethod
    def draw(cls, rng: np.random.Generator) -> FrameClock:
        """A machine rendering at 60-120 Hz (VR-capable PCs cluster near 90 and 120 Hz)."""
        hz = float(rng.choice([60.0, 72.0, 90.0, 90.0, 110.0, 120.0, 120.0]) * rng.uniform(0.97, 1.0))
        return cls(1.0 / hz, float(rng.uniform(0.02, 0.08)), float(rng.uniform(0.002, 0.03)))

    def intervals(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` frame intervals in seconds (always positive)."""
        dt = self.base_dt * (1.0 + self.jitter * rng.standard_normal(n))
        dt = np.where(rng.random(n) < self.drop_prob, dt + self.base_dt, dt)
        dt = np.where(rng.random(n) < self.hitch_prob, dt + rng.uniform(0.01, 0.045, n), dt)
        return np.maximum(dt, 0.25 * self.base_dt)


def step_axis(axis: float, key: int, dt: float, sensitivity: float, gravity: float) -> float:
    """One frame of a Unity keyboard axis: toward ``key`` (-1, 0, +1), snapping to 0 on reversal."""
    if key == 0:
        if axis > 0.0:
            return max(0.0, axis - gravity * dt)
        return min(0.0, axis + gravity * dt)
    if axis * key < 0.0:
        axis = 0.0
    return max(-1.0, min(1.0, axis + key * sensitivity * dt))


@dataclass
class Body:
    """The player's state in DeFINE coordinates: ``x``, ``z`` metres, ``yaw`` degrees, the two input axes."""

    x: float
    z: float
    yaw: float
    axis_v: float = 0.0
    axis_h: float = 0.0

    @property
    def speed(self) -> float:
        """Current forward speed factor (0 = standing)."""
        return abs(self.axis_v)


def step_body(
    body: Body, forward: int, turn: int, dt: float, *, loco: Locomotion, wall_half: float | None
) -> float:
    """Advance ``body`` by one frame with the keys held; return the distance moved in the x-z plane.

    ``wall_half`` is the half width of the (square) room when its walls are present, else None.
    """
    body.axis_h = step_axis(body.axis_h, turn, dt, loco.sensitivity, loco.gravity)
    body.axis_v = step_axis(body.axis_v, forward, dt, loco.sensitivity, loco.gravity)
    body.yaw = (body.yaw + loco.rotation_speed * body.axis_h * dt) % 360.0
    v = max(
        -loco.max_forward_speed,
        min(loco.max_forward_speed, loco.speed * body.axis_v * loco.max_forward_speed),
    )
    if v == 0.0:
        return 0.0
    rad = math.radians(body.yaw)
    nx, nz = body.x + math.sin(rad) * v * dt, body.z + math.cos(rad) * v * dt
    if wall_half is not None:
        lim = wall_half - loco.body_radius
        nx, nz = max(-lim, min(lim, nx)), max(-lim, min(lim, nz))
    moved = math.hypot(nx - body.x, nz - body.z)
    body.x, body.z = nx, nz
    return moved
