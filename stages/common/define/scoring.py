"""DeFINE's end-of-trial results: final distance and score, in the float precision DeFINE computes them.

Unity works in 32-bit floats: positions, ``Time.time`` and the settings' coefficients are ``float``; C#
promotes to ``double`` where a ``double`` enters. Emulating that makes ``trial_results.csv`` carry the same
kind of digits DeFINE's does (``0.277753949165344`` is a float distance printed as a double).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["final_distance", "float_duration", "legacy_score", "path_length", "release_score"]

_f32 = np.float32


def final_distance(
    x: float, z: float, goals: Sequence[tuple[float, float]], active: int | None, deadzone: float = 0.0
) -> float:
    """``minDistance()``: distance (float) from ``(x, z)`` to goal ``active``, or to the nearest goal if None.

    ``d = |(x, z) - goal|`` in float32; ``d < deadzone`` becomes 0.
    """
    candidates = range(len(goals)) if active is None else [active]
    best = _f32(999999)
    for i in candidates:
        gx, gz = goals[i]
        dx, dz = _f32(x) - _f32(gx), _f32(z) - _f32(gz)
        best = min(best, _f32(np.sqrt(dx * dx + dz * dz)))
    if best < _f32(deadzone):
        best = _f32(0)
    return float(best)


def release_score(time_s: float, distance: float, method: dict[str, Any]) -> float:
    """Release build score, clipped at 0.

    ``(speed_coeff * exp(-alpha_t * time) + acc_coeff * exp(-alpha_d * distance)) * scaling_factor``;
    ``-alpha_t * time`` is a float product (both are floats in DeFINE), the rest is double.
    """
    exponent_t = float(_f32(-_f32(method["alpha_t"])) * _f32(time_s))
    speed = float(_f32(method["speed_coeff"])) * math.exp(exponent_t)
    accuracy = float(_f32(method["acc_coeff"])) * math.exp(-float(_f32(method["alpha_d"])) * distance)
    score = (speed + accuracy) * float(_f32(method["scaling_factor"]))
    return max(score, 0.0)


def legacy_score(time_s: float, distance: float, scenario: dict[str, Any]) -> float:
    """Older build: ``1000 * exp(-time_coeff * time - distance_coeff * distance)``.

    Fitted on the published sample session; it reproduces its scores to all 15 printed digits.
    """
    tc = float(_f32(scenario["time_coeff"]))
    dc = float(_f32(scenario["distance_coeff"]))
    return 1000.0 * math.exp(-tc * float(_f32(time_s)) - dc * distance)


def float_duration(start: float, end: float) -> float:
    """``Time.time - startTime`` with both in float, as DeFINE computes a trial's ``time``."""
    return float(_f32(_f32(end) - _f32(start)))


def path_length(x: np.ndarray, z: np.ndarray) -> float:
    """DeFINE's ``pathlength``: float sum of the x-z steps between logged frames."""
    xf, zf = np.asarray(x).astype(np.float32), np.asarray(z).astype(np.float32)
    steps = np.hypot(np.diff(xf), np.diff(zf)).astype(np.float32)
    return float(np.cumsum(steps, dtype=np.float32)[-1]) if steps.size else 0.0
