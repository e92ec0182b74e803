"""The trot gait tracks velocity commands on the simulated Go1 without falling."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from stages.validate_go1.episode import measure
from stages.validate_go1.gait import GaitController, GaitParams
from stages.validate_go1.model import RobotModel
from stages.validate_go1.scene import SceneSpec, build_scene


def _walk(robot: RobotModel, command: tuple[float, float, float], seconds: float = 6.0) -> dict[str, float]:
    """Walk from rest; average the measured twist over the last 3 s."""
    scene = build_scene(robot, SceneSpec((20.0, 20.0), (9.0, 9.0, 0.6), (9.0, 9.0), 0.3))
    data = mujoco.MjData(scene.model)
    scene.reset(data, (0.0, 0.0, 0.0))
    gait = GaitController()
    ticks = round(seconds / gait.params.control_dt)
    vx, vy, wz, low, tilt = [], [], [], math.inf, 0.0
    for k in range(ticks):
        meas, _ = measure(data)
        data.ctrl[:12] = gait.step(command, meas)
        mujoco.mj_step(scene.model, data, nstep=5)
        low = min(low, float(data.qpos[2]))
        tilt = max(tilt, abs(meas.roll), abs(meas.pitch))
        if k >= ticks // 2:
            vx.append(meas.vx)
            vy.append(meas.vy)
            wz.append(meas.yaw_rate)
    return {"vx": np.mean(vx), "vy": np.mean(vy), "wz": np.mean(wz), "low": low, "tilt": tilt}


def test_tracks_forward_0p3(builtin_robot: RobotModel) -> None:
    got = _walk(builtin_robot, (0.3, 0.0, 0.0))
    assert abs(got["vx"] - 0.3) < 0.2 * 0.3, got
    assert abs(got["vy"]) < 0.05 and abs(got["wz"]) < 0.1, got
    assert got["low"] > 0.2 and got["tilt"] < 0.2, got  # no fall, trunk stays level


def test_tracks_turning_0p5(builtin_robot: RobotModel) -> None:
    got = _walk(builtin_robot, (0.0, 0.0, 0.5))
    assert abs(got["wz"] - 0.5) < 0.2 * 0.5, got
    assert got["low"] > 0.2 and got["tilt"] < 0.2, got


def test_tracks_combined_and_sideways(builtin_robot: RobotModel) -> None:
    got = _walk(builtin_robot, (0.4, 0.0, 0.4))
    assert abs(got["vx"] - 0.4) < 0.08 and abs(got["wz"] - 0.4) < 0.08, got
    side = _walk(builtin_robot, (0.0, 0.2, 0.0))
    assert abs(side["vy"] - 0.2) < 0.04, side


def test_commands_are_clipped_and_rate_limited() -> None:
    params = GaitParams()
    gait = GaitController(params)
    shaped = gait._shape((5.0, -5.0, 9.0))
    step = np.asarray(params.max_accel) * params.control_dt
    np.testing.assert_allclose(shaped, [step[0], -step[1], step[2]])
    for _ in range(500):
        shaped = gait._shape((5.0, -5.0, 9.0))
    np.testing.assert_allclose(shaped, [params.max_cmd[0], -params.max_cmd[1], params.max_cmd[2]])


def test_trot_alternates_diagonal_pairs() -> None:
    gait = GaitController()
    seen = set()
    for k in range(40):
        gait.phase = k / 40
        seen.add(tuple(gait.stance_mask()))
    assert seen == {(True, False, False, True), (False, True, True, False)}


def test_bad_gait_params_are_refused() -> None:
    with pytest.raises(ValueError, match="duty"):
        GaitParams(duty=0.95)


def test_reset_keeps_the_settings_and_clears_the_state() -> None:
    params = GaitParams(period=0.5, height=0.27)
    gait = GaitController(params)
    gait.phase, gait.command[:] = 0.7, [0.3, 0.0, 0.2]
    gait.reset()
    assert gait.params is params and gait.phase == 0.0 and gait.command == [0.0, 0.0, 0.0]
    with pytest.raises(TypeError):
        GaitController(params, phase=0.5)  # type: ignore[call-arg]  # state is not a constructor field
