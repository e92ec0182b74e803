"""Analytic kinematics of one Go1 leg (abduction, hip, knee).

Frame: the leg's hip frame, origin at the abduction joint, axes parallel to the trunk's (x forward, y
left, z up). With abduction ``q1`` about x, hip ``q2`` and knee ``q3`` about y, lengths ``l1`` (thigh),
``l2`` (calf) and the signed abduction offset ``d = side * 0.08``:

    x  = -l1 sin q2 - l2 sin(q2 + q3)
    zl = -l1 cos q2 - l2 cos(q2 + q3)          (foot height in the abducted leg plane)
    y  =  d cos q1 - zl sin q1
    z  =  d sin q1 + zl cos q1

The inverse solves the abduction from the y-z projection (the foot lies at distance ``|d|`` from the
leg plane), then the planar two-link problem with the knee bent backwards (``q3 < 0``). The per-leg
functions work on plain floats; the ``legs_*`` functions are the same formulas on numpy arrays of any
number of legs (``(..., 4, 3)``: legs FR, FL, RR, RL last but one), one call for all. The gait inlines
the float formulas (:mod:`stages.validate_go1.gait`: at four legs a numpy call costs more than the
arithmetic it does).
"""

from __future__ import annotations

import math

import numpy as np

from stages.validate_go1.go1_constants import ABDUCTION_OFFSET, CALF_LENGTH, LEG_SIDE, THIGH_LENGTH

__all__ = ["foot_position", "joint_angles", "legs_fk", "legs_ik", "legs_jacobian", "vertical_jacobian"]

_L1 = THIGH_LENGTH
_L2 = CALF_LENGTH
_REACH = _L1 + _L2 - 1e-3


def foot_position(q1: float, q2: float, q3: float, side: float) -> tuple[float, float, float]:
    """Foot centre in the hip frame; ``side`` is +1 for a left leg, -1 for a right one."""
    d = side * ABDUCTION_OFFSET
    x = -_L1 * math.sin(q2) - _L2 * math.sin(q2 + q3)
    zl = -_L1 * math.cos(q2) - _L2 * math.cos(q2 + q3)
    c1, s1 = math.cos(q1), math.sin(q1)
    return x, d * c1 - zl * s1, d * s1 + zl * c1


def joint_angles(px: float, py: float, pz: float, side: float) -> tuple[float, float, float]:
    """Joint angles placing the foot at ``(px, py, pz)`` (hip frame). Unreachable targets are clamped to
    the workspace: full stretch less 1 mm, and at least ``|d|`` from the abduction axis."""
    d = side * ABDUCTION_OFFSET
    r2 = max(py * py + pz * pz, d * d + 1e-6)
    zl = -math.sqrt(r2 - d * d)
    q1 = math.atan2(pz, py) - math.atan2(zl, d)
    q1 = (q1 + math.pi) % (2.0 * math.pi) - math.pi
    length = math.hypot(px, zl)
    scale = min(1.0, _REACH / max(length, 1e-9))
    a, b = -px * scale, -zl * scale  # planar target measured from the downward axis
    cos_knee = (a * a + b * b - _L1 * _L1 - _L2 * _L2) / (2.0 * _L1 * _L2)
    q3 = -math.acos(min(1.0, max(-1.0, cos_knee)))
    q2 = math.atan2(a, b) - math.atan2(_L2 * math.sin(q3), _L1 + _L2 * math.cos(q3))
    return q1, q2, q3


def vertical_jacobian(q1: float, q2: float, q3: float, side: float) -> tuple[float, float, float]:
    """Row ``dz/dq`` of the foot Jacobian: what the weight-bearing torque ``tau = -J^T f`` needs."""
    d = side * ABDUCTION_OFFSET
    s23 = math.sin(q2 + q3)
    x = -_L1 * math.sin(q2) - _L2 * s23
    zl = -_L1 * math.cos(q2) - _L2 * math.cos(q2 + q3)
    c1, s1 = math.cos(q1), math.sin(q1)
    return d * c1 - zl * s1, -c1 * x, c1 * _L2 * s23


_D = LEG_SIDE * ABDUCTION_OFFSET  # signed abduction offsets of the four legs


def legs_fk(q: np.ndarray) -> np.ndarray:
    """Foot positions (..., 4, 3) in each hip frame for joint angles ``q`` (..., 4, 3), legs FR to RL."""
    q1, q2, q3 = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    x = -_L1 * np.sin(q2) - _L2 * np.sin(q2 + q3)
    zl = -_L1 * np.cos(q2) - _L2 * np.cos(q2 + q3)
    c1, s1 = np.cos(q1), np.sin(q1)
    return np.stack([x, _D * c1 - zl * s1, _D * s1 + zl * c1], axis=-1)


def legs_ik(p: np.ndarray) -> np.ndarray:
    """Joint angles (..., 4, 3) for foot positions ``p`` (..., 4, 3) in each hip frame: :func:`joint_angles`
    on arrays, the same operations in the same order."""
    px, py, pz = np.moveaxis(np.asarray(p, dtype=float), -1, 0)
    r2 = np.maximum(py * py + pz * pz, _D * _D + 1e-6)
    zl = -np.sqrt(r2 - _D * _D)
    q1 = np.arctan2(pz, py) - np.arctan2(zl, _D)
    q1 = (q1 + math.pi) % (2.0 * math.pi) - math.pi
    scale = np.minimum(1.0, _REACH / np.maximum(np.hypot(px, zl), 1e-9))
    a, b = -px * scale, -zl * scale
    cos_knee = (a * a + b * b - _L1 * _L1 - _L2 * _L2) / (2.0 * _L1 * _L2)
    q3 = -np.arccos(np.minimum(1.0, np.maximum(-1.0, cos_knee)))
    q2 = np.arctan2(a, b) - np.arctan2(_L2 * np.sin(q3), _L1 + _L2 * np.cos(q3))
    return np.stack([q1, q2, q3], axis=-1)


def legs_jacobian(q: np.ndarray) -> np.ndarray:
    """Foot Jacobians (..., 4, 3, 3): row = x, y, z of the foot; column = q1, q2, q3."""
    q1, q2, q3 = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    s23, c23 = np.sin(q2 + q3), np.cos(q2 + q3)
    x = -_L1 * np.sin(q2) - _L2 * s23
    zl = -_L1 * np.cos(q2) - _L2 * c23
    c1, s1 = np.cos(q1), np.sin(q1)
    dzl2, dzl3 = -x, _L2 * s23
    rows = [
        [np.zeros_like(q1), zl, -_L2 * c23],
        [-(_D * s1 + zl * c1), -s1 * dzl2, -s1 * dzl3],
        [_D * c1 - zl * s1, c1 * dzl2, c1 * dzl3],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)
