"""Unitree Go1 facts in one place: names, link lengths, hip offsets, the home pose and actuator limits.

The numbers are those of MuJoCo Menagerie's ``unitree_go1/go1.xml`` (BSD-3-Clause); the built-in model
(:mod:`stages.validate_go1.builtin_model`) is written from them and a test holds it against Menagerie's.
Legs are ordered FR, FL, RR, RL (Menagerie's actuator order); each leg has abduction (hip), hip (thigh)
and knee (calf) joints.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "ABDUCTION_OFFSET",
    "ACTUATOR_KP",
    "CALF_LENGTH",
    "FEET",
    "FOOT_RADIUS",
    "FORCE_LIMIT",
    "HIP_OFFSETS",
    "HOME_HEIGHT",
    "HOME_JOINTS",
    "JOINT_NAMES",
    "JOINT_RANGES",
    "LEGS",
    "LEG_SIDE",
    "MODEL_TIMESTEP",
    "ROOT_BODY",
    "THIGH_LENGTH",
    "TROT_PAIRS",
]

ROOT_BODY = "trunk"
LEGS: tuple[str, ...] = ("FR", "FL", "RR", "RL")
FEET: tuple[str, ...] = LEGS  # Menagerie names each foot geom after its leg
JOINT_NAMES: tuple[str, ...] = tuple(
    f"{leg}_{part}_joint" for leg in LEGS for part in ("hip", "thigh", "calf")
)

THIGH_LENGTH = 0.213  # hip (thigh) joint to knee, m
CALF_LENGTH = 0.213  # knee to foot centre, m
FOOT_RADIUS = 0.023  # foot sphere, m
ABDUCTION_OFFSET = 0.08  # abduction axis to the thigh's sagittal plane, m
# Abduction joint positions in the trunk frame, m (FR, FL, RR, RL).
HIP_OFFSETS = np.array(
    [[0.1881, -0.04675, 0.0], [0.1881, 0.04675, 0.0], [-0.1881, -0.04675, 0.0], [-0.1881, 0.04675, 0.0]]
)
LEG_SIDE = np.array([-1.0, 1.0, -1.0, 1.0])  # +1 left, -1 right: sign of the abduction offset
TROT_PAIRS: tuple[tuple[int, int], tuple[int, int]] = ((0, 3), (1, 2))  # diagonal pairs FR+RL, FL+RR

HOME_JOINTS = np.tile([0.0, 0.9, -1.8], 4)  # per leg (abduction, hip, knee), rad
HOME_HEIGHT = 0.27  # trunk height of Menagerie's "home" keyframe, m

# (low, high) per joint kind, rad.
JOINT_RANGES: dict[str, tuple[float, float]] = {
    "hip": (-0.863, 0.863),
    "thigh": (-0.686, 4.501),
    "calf": (-2.818, -0.888),
}
ACTUATOR_KP = 100.0  # position actuator gain, N m / rad
FORCE_LIMIT: dict[str, float] = {"hip": 23.7, "thigh": 23.7, "calf": 35.55}  # N m
MODEL_TIMESTEP = 0.002  # MuJoCo's default step, which the Menagerie model keeps, s
