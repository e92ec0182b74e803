"""Light readings: noisy bearing and range to where the light is now, in a forward view, blocked by walls and
obstacles."""

from __future__ import annotations

import math

import numpy as np

from stages.common.nav.observation import ViewSpec
from stages.validate_go1.scenarios import LightOrbit
from stages.validate_go1.sensing import LightSensor, in_field, view_of
from tests.stages.validate_go1.conftest import scenario


def test_reading_is_noisy_but_unbiased(make_scene, rng: np.random.Generator) -> None:
    s = scenario(start=(0.0, 0.0, 0.5), goal=(3.0, 0.0), light=(3.0, 1.0, 0.6))
    scene, data = make_scene(s)
    scene.reset(data, s.start)
    sensor = LightSensor(scene, rng)
    readings = [sensor.read(data, 0.0, 0.0, 0.5) for _ in range(400)]
    assert all(r.visible for r in readings)
    bearings = np.array([r.bearing for r in readings])
    hx, hy = sensor.head(data)
    true_bearing = math.atan2(1.0 - hy, 3.0 - hx) - 0.5
    assert abs(bearings.mean() - true_bearing) < 0.01
    assert 0.02 < bearings.std() < 0.04  # sigma 0.03 rad
    estimates = np.array([r.estimate for r in readings])
    np.testing.assert_allclose(estimates.mean(axis=0), [3.0, 1.0], atol=0.05)


def test_it_reads_where_the_moving_light_is_and_not_when_dark(make_scene, rng: np.random.Generator) -> None:
    s = scenario(start=(0.0, 0.0, 0.0), goal=(2.0, 0.0), orbit=LightOrbit(1.0))
    scene, data = make_scene(s)
    scene.reset(data, s.start)
    sensor = LightSensor(scene, rng, bearing_sigma=0.0, range_sigma=0.0)
    for t in (0.0, 1.0, 2.5):
        data.mocap_pos[scene.light_mocap] = s.light_at(t)
        np.testing.assert_allclose(sensor.read(data, 0.0, 0.0, 0.0).estimate, s.light_at(t)[:2], atol=1e-9)
    assert not sensor.read(data, 0.0, 0.0, 0.0, lit=False).visible


def test_a_light_flush_on_a_wall_stays_in_view(make_scene, rng: np.random.Generator) -> None:
    s = scenario(start=(0.0, 0.0, 0.0), goal=(4.8, 1.0), light=(5.0, 1.0, 0.6))  # on the east wall's face
    scene, data = make_scene(s)
    scene.reset(data, s.start)
    sensor = LightSensor(scene, rng)
    seen = []
    for k in range(60):  # walking along: the ray meets the wall at the light itself, from every angle
        scene.reset(data, (-2.0 + 0.1 * k, -2.0 + 0.05 * k, 0.0))
        seen.append(sensor.line_of_sight(data))
    assert all(seen)


def test_obstacle_between_robot_and_light_occludes(make_scene, rng: np.random.Generator) -> None:
    blocked = scenario(start=(0.0, 0.0, 0.0), goal=(4.0, 0.0), obstacles=((2.0, 0.15, 0.1, 0.5),))
    scene, data = make_scene(blocked)
    scene.reset(data, blocked.start)
    sensor = LightSensor(scene, rng)
    assert not sensor.line_of_sight(data)
    assert not sensor.read(data, 0.0, 0.0, 0.0).visible
    beside = scenario(start=(0.0, 0.0, 0.0), goal=(4.0, 0.0), obstacles=((2.0, 2.0, 0.1, 0.5),))
    scene, data = make_scene(beside)
    scene.reset(data, beside.start)
    assert LightSensor(scene, rng).read(data, 0.0, 0.0, 0.0).visible


def test_out_of_range_is_not_seen(make_scene, rng: np.random.Generator) -> None:
    s = scenario(start=(-4.0, 0.0, 0.0), goal=(4.0, 0.0))
    scene, data = make_scene(s)
    scene.reset(data, s.start)
    assert not LightSensor(scene, rng, ViewSpec(max_range_m=5.0)).read(data, -4.0, 0.0, 0.0).visible


def test_only_what_is_in_front_within_the_view_is_seen(make_scene, rng: np.random.Generator) -> None:
    s = scenario(start=(0.0, 0.0, 0.0), goal=(3.0, 0.0), light=(3.0, 0.0, 0.6))
    scene, data = make_scene(s)
    view = ViewSpec(half_angle_deg=45.0)
    sensor = LightSensor(scene, rng, view, bearing_sigma=0.0, range_sigma=0.0)
    seen = {}
    for yaw_deg in (0, 30, 40, 50, 90, 180, -40, -50):
        scene.reset(data, (0.0, 0.0, math.radians(yaw_deg)))
        seen[yaw_deg] = sensor.read(data, 0.0, 0.0, math.radians(yaw_deg)).visible
    # the light is 3 m ahead along +x; seen from the head (0.3 m ahead of the trunk, so it swings out as
    # the robot turns) its bearing is the turn plus about 4 degrees at 40: in a 45-degree half angle
    assert seen == {0: True, 30: True, 40: True, 50: False, 90: False, 180: False, -40: True, -50: False}
    wide = LightSensor(scene, rng, ViewSpec(half_angle_deg=180.0), bearing_sigma=0.0, range_sigma=0.0)
    scene.reset(data, (0.0, 0.0, math.pi))
    reading = wide.read(data, 0.0, 0.0, math.pi)
    assert reading.visible
    np.testing.assert_allclose(reading.estimate, (3.0, 0.0), atol=1e-9)  # from the head, exactly the light


def test_the_view_is_trainings_rule(make_scene, rng: np.random.Generator) -> None:
    """The sensor's in-view decision is ViewSpec.in_view from the head, for lights all round the robot."""
    s = scenario(start=(0.0, 0.0, 0.3), goal=(3.0, 0.0), light=(3.0, 0.0, 0.6))
    scene, data = make_scene(s)
    scene.reset(data, s.start)
    view = ViewSpec()
    sensor = LightSensor(scene, rng, view)
    head = np.array([sensor.head(data)])
    for a in np.linspace(-math.pi, math.pi, 37):
        light = (2.0 * math.cos(a), 2.0 * math.sin(a))
        data.mocap_pos[scene.light_mocap] = (*light, 0.6)
        expected = view.in_view(head, np.array([0.3]), np.array([light]))[0]
        assert sensor.read(data, 0.0, 0.0, 0.3).visible == expected


def test_in_field_is_view_spec_in_view_point_by_point() -> None:
    rng = np.random.default_rng(5)
    for view in (ViewSpec(), ViewSpec(30.0, 4.0), ViewSpec(180.0)):
        head, yaw, points = (
            rng.uniform(-5, 5, (500, 2)),
            rng.uniform(-7, 7, 500),
            rng.uniform(-5, 5, (500, 2)),
        )
        want = view.in_view(head, yaw, points)
        got = [
            in_field(view, tuple(h), float(a), tuple(p)) for h, a, p in zip(head, yaw, points, strict=True)
        ]
        assert got == want.tolist() and sum(got) > 0


def test_the_robot_sees_with_the_policys_own_field_of_view() -> None:
    from types import SimpleNamespace  # noqa: PLC0415

    trained = SimpleNamespace(features=SimpleNamespace(sightings=SimpleNamespace(view=ViewSpec(30.0, 6.0))))
    assert view_of(trained) == ViewSpec(30.0, 6.0)
    assert view_of(SimpleNamespace(features=SimpleNamespace())) == ViewSpec()  # a circle-cue policy
