"""The speed work changes no number: the vectorised IK is the per-leg IK, the gait's joint targets and a
short episode's trace are the ones the code gave before (``speed_reference.py`` saved them from it)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from stages.common.nav.belief import CueSpec
from stages.common.nav.mdp import EXIT, Grid
from stages.common.nav.observation import SightingStream
from stages.validate_go1.episode import _REACH, Monitor
from stages.validate_go1.go1_constants import JOINT_RANGES, LEG_SIDE
from stages.validate_go1.ik import joint_angles, legs_ik
from stages.validate_go1.mapping import RangeScanner
from stages.validate_go1.navigator import LightMemory
from stages.validate_go1.observations import Observations
from stages.validate_go1.occupancy import Occupancy, blocked_next_states
from stages.validate_go1.planning import exit_distribution
from stages.validate_go1.sensing import LightReading
from tests.stages.validate_go1.conftest import scenario
from tests.stages.validate_go1.speed_reference import (
    POLICY_REFERENCE,
    REFERENCE,
    episode_trace,
    gait_targets,
    trace_arrays,
)


@pytest.fixture(scope="module")
def saved() -> dict[str, np.ndarray]:
    with np.load(REFERENCE) as z:
        return {k: z[k] for k in z.files}


def test_vectorised_ik_equals_the_per_leg_ik(rng: np.random.Generator) -> None:
    # feet in and out of reach (clamped), under, beside and behind each hip, and at the abduction axis
    feet = np.column_stack([rng.uniform(-0.45, 0.45, 4000), rng.uniform(-0.3, 0.3, 4000),
                            rng.uniform(-0.48, 0.1, 4000)]).reshape(-1, 4, 3)  # fmt: skip
    feet[0] = 0.0
    want = np.array([[joint_angles(*p[i], LEG_SIDE[i]) for i in range(4)] for p in feet])
    np.testing.assert_allclose(legs_ik(feet), want, rtol=0, atol=1e-12)  # one call for every foot
    np.testing.assert_allclose(legs_ik(feet[1]), want[1], rtol=0, atol=1e-12)


def test_gait_targets_are_the_old_ones(saved: dict[str, np.ndarray]) -> None:
    np.testing.assert_allclose(gait_targets(), saved["gait"], rtol=0, atol=1e-12)


def _assert_same_trace(got: dict[str, np.ndarray], saved: dict[str, np.ndarray]) -> None:
    np.testing.assert_allclose(got["pose"], saved["trace_pose"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(got["body"], saved["trace_body"], rtol=0, atol=1e-4)  # rounded to 4 places
    for key in ("commands", "readings", "light"):
        np.testing.assert_allclose(got[key], saved[f"trace_{key}"], rtol=0, atol=1e-9, err_msg=key)
    for key in ("modes", "counts", "outcome"):
        np.testing.assert_array_equal(got[key], saved[f"trace_{key}"], err_msg=key)


def test_a_short_episode_is_the_old_one(saved: dict[str, np.ndarray]) -> None:
    _assert_same_trace(trace_arrays(episode_trace()), saved)


def test_the_monitor_looks_for_contacts_wherever_a_part_of_the_robot_can_reach(make_scene, rng) -> None:
    # the monitor checks contacts only with the trunk within _REACH of a wall or box: no robot geom's
    # bounding sphere reaches farther from the trunk's centre, whatever the joints
    box = (1.0, 1.0, 0.2, 0.3)
    s = scenario(start=(-1.0, 0.0, 0.0), goal=(3.0, 3.0), obstacles=(box,))
    scene, data = make_scene(s)
    model, robot = scene.model, sorted(scene.robot_geoms)
    low, high = np.array([JOINT_RANGES[k] for k in ("hip", "thigh", "calf")] * 4).T
    far = 0.0
    for _ in range(300):
        scene.reset(data, (0.0, 0.0, rng.uniform(-np.pi, np.pi)))
        data.qpos[7:19] = rng.uniform(low, high)
        mujoco.mj_kinematics(model, data)
        reach = np.hypot(*(data.geom_xpos[robot, :2] - data.qpos[:2]).T) + model.geom_rbound[robot]
        far = max(far, float(reach.max()))
    assert far < _REACH, far
    # and a robot standing against the box is seen touching it
    monitor = Monitor(scene, s, 0.01)
    scene.reset(data, (box[0] - box[2] - 0.15, box[1], 0.0))
    mujoco.mj_forward(model, data)
    assert monitor.check(data, 0.0, False) is None and monitor.touching and monitor.contacts == 1


def test_a_scan_keeps_its_own_arrays_when_the_scanner_reuses_its_buffers(make_scene) -> None:
    # the scanner rewrites its ray buffers every scan; the scans the map and the search keep must not change
    s = scenario(start=(-1.0, 0.0, 0.0), goal=(3.0, 3.0), obstacles=((1.0, 0.0, 0.2, 0.3),))
    scene, data = make_scene(s)
    scanner = RangeScanner(scene, np.random.default_rng(0))
    scene.reset(data, s.start)
    mujoco.mj_forward(scene.model, data)
    first = scanner.scan(data, 0.0)
    kept = (first.angles.copy(), first.ranges.copy())
    scene.reset(data, (2.0, 2.0, 1.0))
    mujoco.mj_forward(scene.model, data)
    second = scanner.scan(data, 1.0)
    np.testing.assert_array_equal(first.angles, kept[0])
    np.testing.assert_array_equal(first.ranges, kept[1])
    assert first.ranges[0] == pytest.approx(1.8 - 0.25, abs=0.05)  # the box ahead, from the head site
    assert not np.array_equal(first.ranges, second.ranges)


def test_segment_free_is_the_point_by_point_test(rng: np.random.Generator) -> None:
    # long segments are tested in one numpy pass: the same points k / n along them, the same cells
    occ = Occupancy((8.0, 6.0), obstacles=((1.0, 0.5, 0.4, 0.3), (-2.0, -1.0, 0.3, 0.6)))

    def by_points(a: tuple[float, float], b: tuple[float, float]) -> bool:
        n = max(1, math.ceil(math.dist(a, b) / (occ.cell / 2)))
        return all(occ.free(a[0] + k / n * (b[0] - a[0]), a[1] + k / n * (b[1] - a[1])) for k in range(n + 1))

    ends = rng.uniform((-4.2, -3.2), (4.2, 3.2), (3000, 2, 2))  # some ends outside the room
    ends[:1000, 1] = ends[:1000, 0] + rng.normal(0.0, 0.3, (1000, 2))  # short ones: the float loop
    got = [occ.segment_free(tuple(a), tuple(b)) for a, b in ends]
    assert got == [by_points(tuple(a), tuple(b)) for a, b in ends]
    assert 0.2 < np.mean(got) < 0.8


def test_the_exit_distribution_is_the_per_move_bincount(rng: np.random.Generator) -> None:
    # exit_distribution gathers each move's sources once; a step must add the same terms in the same order
    # as a bincount per move (the code before), to the last bit
    def per_move(q: np.ndarray, nxt: np.ndarray, start: int) -> np.ndarray:
        top = q.max(axis=2, keepdims=True)
        with np.errstate(invalid="ignore", over="ignore"):
            p = np.nan_to_num(np.exp(q - np.where(np.isfinite(top), top, 0.0)))
            p /= np.where(p.sum(axis=2, keepdims=True) > 0, p.sum(axis=2, keepdims=True), 1.0)
        here, out = np.zeros(q.shape[1]), np.zeros(q.shape[1])
        here[start] = 1.0
        for t in range(q.shape[0]):
            out += here * p[t, :, EXIT]
            step = np.zeros(q.shape[1])
            for a in range(nxt.shape[1]):
                ok = nxt[:, a] >= 0
                step += np.bincount(nxt[ok, a], here[ok] * p[t, ok, a], minlength=q.shape[1])
            here = step
        return out

    for grid in (Grid((6.0, 5.0)), Grid((10.0, 8.0))):
        blocked = rng.random(grid.n_states) < 0.15
        nxt = blocked_next_states(grid, blocked)
        q = rng.normal(0.0, 2.0, (24, grid.n_states, 9))
        q[:, blocked] = -np.inf
        q[rng.random(q.shape) < 0.05] = -np.inf
        if grid.n_states > 200:  # a +inf and a NaN: the soft policy's replacements of them
            free = np.flatnonzero(~blocked)
            q[3, free[5], 2], q[4, free[9], 6] = np.inf, np.nan
        for start in rng.choice(np.flatnonzero(~blocked), 4, replace=False):
            got, want = exit_distribution(q, nxt, int(start)), per_move(q, nxt, int(start))
            np.testing.assert_array_equal(got, want)
            assert 0.0 < want.sum() <= 1.0 + 1e-12 and (want > 0).sum() > 5  # spread over many cells


def test_the_light_memory_is_the_eager_stream_and_cue(rng: np.random.Generator) -> None:
    # LightMemory keeps its ticks in lists and adds sightings to the cue's sums only when the cue is read:
    # the stream and every cue must be those of a SightingStream and Observations fed tick by tick
    memory, stream, eager = LightMemory(CueSpec()), SightingStream(1), Observations(CueSpec())
    for k in range(300):
        t, visible = 0.1 * k, bool(rng.random() < 0.6)
        xy = (float(np.cos(t) + rng.normal(0, 0.05)), float(np.sin(t) + rng.normal(0, 0.05)))
        reading = LightReading(visible, 0.0, 1.0, xy) if visible else LightReading(False)
        memory.add(t, reading)
        stream.add(t, np.asarray(xy if visible else (0.0, 0.0)), in_view=visible)
        if visible:
            eager.add(t, *xy)
        if k % 7 == 0 and memory.seen:  # read the cue now and then, as a cue navigator does every tick
            got, want = memory.cue(t), eager.cue(t)
            np.testing.assert_array_equal(got.points, want.points)
            np.testing.assert_array_equal(got.scalars, want.scalars)
    got_s, want_s = memory.sightings(), stream.sightings()
    for name in ("t", "xy", "fly", "in_view"):
        np.testing.assert_array_equal(getattr(got_s, name), getattr(want_s, name), err_msg=name)
        assert getattr(got_s, name).dtype == getattr(want_s, name).dtype
    assert 100 < int(got_s.in_view.sum()) < 250


def test_a_short_policy_episode_is_the_old_one() -> None:
    # the policy navigator on a small saved sightings policy: its decisions, stop points (the exit mass,
    # asked three times), light memory, map and scans as the code before the speed work gave them
    with np.load(POLICY_REFERENCE) as z:
        saved = {k: z[k] for k in z.files}
    got = trace_arrays(episode_trace("policy"))
    _assert_same_trace(got, saved)
    assert got["counts"][1] > 10  # it decided again and again
