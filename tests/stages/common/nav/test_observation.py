"""The observation stream: every fly shown, in/out of view from the pose, causal, the robot's form equal."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from schemas.errors import ConfigError
from stages.common.nav.observation import (
    DEFAULT_HALF_ANGLE_DEG,
    Sightings,
    SightingStream,
    ViewSpec,
    episode_flies,
    sightings_from_episode,
)


def _circle(t: np.ndarray, centre: tuple[float, float], radius: float) -> np.ndarray:
    return np.asarray(centre) + radius * np.c_[np.cos(0.8 * t), np.sin(0.8 * t)]


@pytest.fixture
def trial() -> dict[str, np.ndarray]:
    t = np.arange(0.0, 12.0, 0.1)
    pose = np.c_[np.linspace(-3, 1, t.size), np.zeros(t.size)]
    yaw = np.where(t < 6.0, 0.0, np.pi)  # faces +x, then turns around to face -x
    return {"t": t, "pose": pose, "yaw": yaw}


def test_default_view_is_unity_default_camera_on_16_by_9() -> None:
    assert math.isclose(DEFAULT_HALF_ANGLE_DEG, 45.7)  # atan(tan(30 deg) * 16 / 9)
    assert ViewSpec().max_range_m is None


def test_in_view_follows_heading_half_angle_and_range() -> None:
    view = ViewSpec(half_angle_deg=45.0, max_range_m=5.0)
    here = np.zeros((5, 2))
    flies = np.array([[2.0, 0.1], [0.1, 2.0], [-2.0, 0.0], [2.0, 1.9], [6.0, 0.0]])
    np.testing.assert_array_equal(view.in_view(here, np.zeros(5), flies), [True, False, False, True, False])
    # facing +y (yaw pi/2) the second one is ahead
    assert view.in_view(here[:1], np.array([math.pi / 2]), flies[1:2])[0]
    # angle wrap: facing almost -x from both sides of pi
    assert view.in_view(here[:1], np.array([math.pi - 0.01]), np.array([[-2.0, -0.05]]))[0]
    assert view.in_view(here[:1], np.array([-math.pi + 0.01]), np.array([[-2.0, 0.05]]))[0]


def test_every_fly_shown_every_sample_marked(trial: dict[str, np.ndarray]) -> None:
    t = trial["t"]
    a, b = _circle(t, (3.0, 0.0), 0.8), _circle(t, (-4.0, 0.0), 0.8)
    b[5] = np.nan  # a sample that was not reconstructed is not a sample
    s = sightings_from_episode([(t, a), (t, b)], t, trial["pose"], trial["yaw"], ViewSpec(45.0))
    assert len(s) == 2 * t.size - 1 and s.n_flies == 2
    assert np.all(np.diff(s.t) >= 0)
    np.testing.assert_array_equal(np.bincount(s.fly), [t.size, t.size - 1])
    # fly 0 (ahead while facing +x) is in view before the turn, fly 1 (behind) after it
    early, late = s.t < 6.0, s.t >= 6.0
    assert s.in_view[early & (s.fly == 0)].all() and not s.in_view[early & (s.fly == 1)].any()
    assert s.in_view[late & (s.fly == 1)].all() and not s.in_view[late & (s.fly == 0)].any()
    assert len(s.seen()) == int(s.in_view.sum())


def test_nothing_after_the_query_time_and_pose_is_held_not_interpolated(trial: dict) -> None:
    t = trial["t"]
    fly = _circle(t, (3.0, 0.0), 0.8)
    s = sightings_from_episode([(t, fly)], t, trial["pose"], trial["yaw"])
    cut = s.until(4.05)
    assert cut.t.max() <= 4.05 and len(cut) == int((t <= 4.05).sum())
    other = fly.copy()
    other[t > 4.05] += 2.0  # another future changes nothing seen up to then
    cut2 = sightings_from_episode([(t, other)], t, trial["pose"], trial["yaw"]).until(4.05)
    np.testing.assert_array_equal(cut.xy, cut2.xy)
    np.testing.assert_array_equal(cut.in_view, cut2.in_view)
    # a fly sample between two poses uses the earlier pose (facing +x at 5.95 until the turn at 6.0)
    s2 = sightings_from_episode([(np.array([5.99]), np.array([[4.0, 0.0]]))], t, trial["pose"], trial["yaw"])
    assert s2.in_view[0]


def test_goal_order_is_kept_and_nothing_says_which_goal_was_reached(trial: dict) -> None:
    t = trial["t"]
    a, b = _circle(t, (3.0, 0.0), 0.8), _circle(t, (-4.0, 0.0), 0.8)
    s = sightings_from_episode([(t, a), (t, b)], t, trial["pose"], trial["yaw"])
    swapped = sightings_from_episode([(t, b), (t, a)], t, trial["pose"], trial["yaw"])
    # swapping the goal order swaps the labels and nothing else
    key = lambda x, f: np.lexsort((x.xy[:, 1], x.xy[:, 0], f, x.t))  # noqa: E731
    i, j = key(s, s.fly), key(swapped, 1 - swapped.fly)
    np.testing.assert_array_equal(s.xy[i], swapped.xy[j])
    np.testing.assert_array_equal(s.in_view[i], swapped.in_view[j])
    np.testing.assert_array_equal(s.fly[i], 1 - swapped.fly[j])
    assert set(vars(s)) == {"t", "xy", "fly", "in_view", "n_flies"}


def test_stream_equals_the_batch_form(trial: dict) -> None:
    t = trial["t"]
    fly = _circle(t, (3.0, 0.0), 0.8)
    batch = sightings_from_episode([(t, fly)], t, trial["pose"], trial["yaw"])
    stream = SightingStream(n_flies=1, capacity=4)
    for i in range(t.size):
        stream.observe(float(t[i]), trial["pose"][i], float(trial["yaw"][i]), fly[i])
    got = stream.sightings()
    for name in ("t", "xy", "fly", "in_view"):
        np.testing.assert_array_equal(getattr(got, name), getattr(batch, name))
    with pytest.raises(ConfigError, match="before the last"):
        stream.add(0.0, np.zeros(2))
    with pytest.raises(ConfigError, match="fly 3"):
        stream.add(99.0, np.zeros(2), fly=3)


def test_episode_flies_reads_flies_never_the_resolved_goals_track() -> None:
    t = np.arange(3.0)
    older = SimpleNamespace(t=t, stimulus_xy=np.ones((3, 2)), path="e.mcap")
    with pytest.raises(ConfigError, match=r"e\.mcap: no 'flies'"):
        episode_flies(older)
    unknown = SimpleNamespace(t=t, stimulus_xy=np.ones((3, 2)), flies=())
    assert episode_flies(unknown) == ()  # the resolved goal's fly is outcome information: not used
    two = SimpleNamespace(
        t=t, stimulus_xy=np.ones((3, 2)), flies=((t, np.ones((3, 2))), (t, np.zeros((3, 2))))
    )
    got = episode_flies(two)
    assert len(got) == 2 and np.all(got[1][1] == 0)


def test_bad_input_is_refused() -> None:
    with pytest.raises(ConfigError, match="half_angle"):
        ViewSpec(half_angle_deg=0.0)
    with pytest.raises(ConfigError, match="sorted"):
        Sightings(np.array([1.0, 0.0]), np.zeros((2, 2)), np.zeros(2, dtype=int), np.ones(2, dtype=bool))
    with pytest.raises(ConfigError, match="pose"):
        sightings_from_episode([], np.zeros(0), np.zeros((0, 2)), np.zeros(0))
    assert ViewSpec.from_dict(ViewSpec(30.0, 4.0).to_dict()) == ViewSpec(30.0, 4.0)
