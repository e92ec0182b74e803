"""Analytic leg kinematics against MuJoCo's forward kinematics."""

from __future__ import annotations

import mujoco
import numpy as np

from stages.validate_go1.builtin_model import builtin_go1_xml
from stages.validate_go1.go1_constants import FEET, HIP_OFFSETS, HOME_JOINTS, LEG_SIDE
from stages.validate_go1.ik import joint_angles, legs_fk, legs_ik, legs_jacobian, vertical_jacobian


def _random_joints(rng: np.random.Generator, n: int = 4) -> np.ndarray:
    return np.column_stack([rng.uniform(-0.6, 0.6, n), rng.uniform(0.0, 1.8, n), rng.uniform(-2.7, -0.95, n)])


def test_fk_matches_mujoco(rng: np.random.Generator) -> None:
    m = mujoco.MjModel.from_xml_string(builtin_go1_xml())
    d = mujoco.MjData(m)
    for _ in range(5):
        q = _random_joints(rng)
        d.qpos[:7] = (0, 0, 0, 1, 0, 0, 0)
        d.qpos[7:] = q.ravel()
        mujoco.mj_kinematics(m, d)
        feet = np.array([d.geom_xpos[m.geom(f).id] for f in FEET]) - HIP_OFFSETS
        np.testing.assert_allclose(legs_fk(q), feet, atol=1e-12)


def test_ik_inverts_fk(rng: np.random.Generator) -> None:
    q = _random_joints(rng)
    np.testing.assert_allclose(legs_ik(legs_fk(q)), q, atol=1e-9)
    home = HOME_JOINTS.reshape(4, 3)
    foot = legs_fk(home)
    np.testing.assert_allclose(foot[:, 0], 0.0, atol=1e-12)  # home puts each foot under its hip
    np.testing.assert_allclose(foot[:, 1], 0.08 * LEG_SIDE, atol=1e-12)


def test_unreachable_target_is_clamped_to_full_stretch() -> None:
    q1, q2, q3 = joint_angles(0.0, -0.08, -1.0, -1.0)
    assert np.isfinite([q1, q2, q3]).all()
    assert abs(q3) < 0.2  # knee (almost) straight


def test_jacobian_matches_finite_differences(rng: np.random.Generator) -> None:
    q = _random_joints(rng)
    jac, eps = legs_jacobian(q), 1e-7
    numeric = np.stack([(legs_fk(q + eps * np.eye(3)[k]) - legs_fk(q)) / eps for k in range(3)], axis=2)
    np.testing.assert_allclose(jac, numeric, atol=1e-6)
    rows = np.array([vertical_jacobian(*q[i], LEG_SIDE[i]) for i in range(4)])
    np.testing.assert_allclose(rows, jac[:, 2, :], atol=1e-12)
