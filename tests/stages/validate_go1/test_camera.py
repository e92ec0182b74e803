"""The rendered-camera light sensor: it finds the light in its image where the geometric sensor says it is,
and not behind a wall, behind its back, or when the light is dark."""

from __future__ import annotations

import math

import numpy as np
import pytest

from stages.common.nav.observation import ViewSpec
from stages.validate_go1.camera import CameraSensor
from stages.validate_go1.errors import Go1ConfigError
from tests.stages.validate_go1.conftest import scenario


@pytest.fixture
def camera(make_scene):
    """A camera sensor in a 10 x 10 m room with a 2 m wall segment across x = 1 (y from 1 to 3)."""
    s = scenario(start=(-3.0, 0.0, 0.0), goal=(3.0, 0.0), obstacles=((1.0, 2.0, 0.1, 1.0),))
    scene, data = make_scene(s)
    try:
        sensor = CameraSensor(scene)
    except Go1ConfigError as err:  # no headless OpenGL on this machine: the message names the packages
        pytest.skip(str(err))
    yield sensor, scene, data
    sensor.close()


def _place(scene, data, robot: tuple[float, float, float], light: tuple[float, float, float]) -> None:
    scene.reset(data, robot)
    data.mocap_pos[scene.light_mocap] = light


def test_the_camera_sees_a_light_in_front_where_it_is(camera) -> None:
    sensor, scene, data = camera
    for light in ((3.0, 0.0, 0.6), (2.0, -2.5, 1.0), (-1.0, 0.8, 0.6)):
        _place(scene, data, (-3.0, 0.0, 0.0), light)
        reading = sensor.read(data, -3.0, 0.0, 0.0)
        assert reading.visible, light
        np.testing.assert_allclose(reading.estimate, light[:2], atol=0.1)
        truth = sensor.geometric.truth(data, 0.0)
        assert abs(reading.bearing - truth.bearing) < math.radians(1.0)
        assert abs(reading.range - truth.range) < 0.05
    rgb, depth = sensor.render(data, 0.0)
    assert rgb.shape == (180, 320, 3) and depth.shape == (180, 320)
    head_x = sensor.geometric.head(data)[0]
    assert depth[89:91, 159:161] == pytest.approx(5.0 - head_x, abs=0.02)  # straight ahead: the east wall


def test_the_camera_does_not_see_a_light_behind_a_wall_its_back_or_dark(camera) -> None:
    sensor, scene, data = camera
    _place(scene, data, (-3.0, 2.0, 0.0), (3.0, 2.0, 0.6))  # the wall segment at x = 1 is in between
    assert not sensor.geometric.truth(data, 0.0).visible
    assert not sensor.read(data, -3.0, 2.0, 0.0).visible
    _place(scene, data, (-3.0, 0.0, math.pi), (3.0, 0.0, 0.6))  # in clear view, but behind the robot
    assert not sensor.read(data, -3.0, 0.0, math.pi).visible
    _place(scene, data, (-3.0, 0.0, 0.0), (3.0, 0.0, 0.6))
    assert sensor.read(data, -3.0, 0.0, 0.0).visible
    assert not sensor.read(data, -3.0, 0.0, 0.0, lit=False).visible  # the bulb and its light are off
    stats = sensor.stats.to_dict()
    assert stats["readings"] == 4 and stats["both"] == 1 and stats["neither"] == 3
    assert stats["detection_agreement"] == 1.0 and stats["ms_per_reading"] > 0


def test_the_goal_disc_is_not_in_the_robots_image(camera) -> None:
    sensor, scene, data = camera
    _place(scene, data, (2.0, 0.0, 0.0), (-4.0, -4.0, 0.6))  # looking at the goal disc (3, 0), light away
    rgb, _ = sensor.render(data, 0.0)
    green = (rgb[..., 1].astype(int) - rgb[..., 0] > 40) & (rgb[..., 1].astype(int) - rgb[..., 2] > 40)
    assert not green.any()


def test_a_view_too_wide_for_one_camera_is_refused(make_scene) -> None:
    scene, _ = make_scene(scenario())
    with pytest.raises(Go1ConfigError, match="too wide"):
        CameraSensor(scene, ViewSpec(half_angle_deg=120.0))


def test_a_run_with_the_camera_reports_its_cost_and_agreement(small_policy, tmp_path) -> None:
    from stages.validate_go1 import Go1Config, run  # noqa: PLC0415
    from tests.stages.validate_go1.test_run import _scenarios_file  # noqa: PLC0415

    try:
        from stages.validate_go1.camera import gl_context  # noqa: PLC0415

        gl_context(32, 32).free()
    except Go1ConfigError as err:
        pytest.skip(str(err))
    config = Go1Config(
        policy=small_policy, out=tmp_path / "report", scenarios=_scenarios_file(tmp_path), model="builtin",
        executor="serial", timeout_s=8.0, progress=False, record=False, baselines=("circle_fit",),
        sensor="camera",
    )  # fmt: skip
    summary = run(config).summary
    cam = summary["camera"]
    assert summary["settings"]["sensor"] == "camera"
    assert cam["episodes"] == 4 and cam["readings"] >= 4 * 70  # 2 scenarios x 2 controllers, 10 Hz
    assert cam["both"] + cam["camera_only"] + cam["geometric_only"] + cam["neither"] == cam["readings"]
    assert cam["both"] > 0 and cam["detection_agreement"] >= 0.9
    assert cam["bearing_abs_err_deg"] < 1.0 and cam["range_abs_err_m"] < 0.1 and cam["ms_per_reading"] > 0
