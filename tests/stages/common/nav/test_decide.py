"""Contract C: a sightings policy decides from what was seen (learned stop, path, blocked cells), in numpy."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from schemas.errors import ConfigError
from stages.common.nav.observation import Sightings, SightingStream
from stages.common.nav.policy import Policy
from tests.stages.common.nav.policy_fixtures import make_policy

ROOM = (10.0, 10.0)


@pytest.fixture(scope="module")
def policy(tmp_path_factory: pytest.TempPathFactory) -> Policy:
    return Policy.load(make_policy(tmp_path_factory.mktemp("sight"), epochs=60))


def _arc(centre: np.ndarray, until: float, radius: float = 0.75) -> Sightings:
    """The synthetic walkers' fly (1 rad/s around ``centre``) seen at 50 Hz up to ``until``."""
    stream = SightingStream()
    for t in np.arange(0.0, until, 0.02):
        stream.add(float(t), centre + radius * np.array([np.cos(t), np.sin(t)]))
    return stream.sightings()


def test_decision_is_the_soft_policys_at_the_robots_cell(policy: Policy) -> None:
    seen = _arc(np.array([2.0, -1.5]), 8.0)
    d = policy.decide(ROOM, np.array([-3.0, 2.0]), seen, now=8.0)
    grid = policy.grid(ROOM)
    assert np.allclose(d.waypoints[0], grid.centres()[grid.state_of(np.array([-3.0, 2.0]))])
    assert 0.0 <= d.p_exit <= 1.0
    assert d.stop == (len(d.waypoints) == 1) and (d.next_xy is None) == d.stop
    if not d.stop:
        assert np.allclose(d.next_xy, d.waypoints[1])
        assert np.abs(d.next_xy - d.waypoints[0]).max() == pytest.approx(grid.cell_size_m)


@pytest.mark.slow
def test_following_decisions_leads_to_the_circle_it_sees(policy: Policy) -> None:
    """Closed loop: each step decides from the fly seen up to now, one model step of time per move."""
    rng = np.random.default_rng(5)
    near = stopped = 0
    for _ in range(10):
        centre, xy = rng.uniform(-3.5, 3.5, 2), rng.uniform(-4.5, 4.5, 2)
        seen, now = _arc(centre, 60.0), 0.0
        for _ in range(60):
            d = policy.decide(ROOM, xy, seen.until(now), now=now)
            if d.stop:
                break
            xy, now = d.next_xy, now + policy.seconds_per_step
        near += float(np.linalg.norm(xy - centre)) <= 1.0
        stopped += d.stop
    assert near >= 7
    assert stopped >= 1  # the learned stop is used (how often it comes near the centre: docs/TRAINING.md)


def test_blocked_cells_are_never_on_the_path(policy: Policy) -> None:
    grid = policy.grid(ROOM)
    seen = _arc(np.array([3.0, 0.0]), 0.5)
    start = np.array([-3.0, 0.0])
    wall = np.zeros((grid.ny, grid.nx), dtype=bool)
    wall[5:15, 10] = True  # a wall across the straight line
    d = policy.decide(ROOM, start, seen, now=0.5, blocked=wall)
    assert not wall.reshape(-1)[grid.state_of(d.waypoints)].any()
    # every neighbour but the one to the north blocked: the only move left is north
    s = int(grid.state_of(start))
    around = np.zeros(grid.n_states, dtype=bool)
    nxt = grid.next_states()[s]
    around[nxt[nxt >= 0]] = True
    north = int(nxt[2])
    around[north] = False
    d = policy.decide(ROOM, start, seen, now=0.5, blocked=around)
    assert d.stop or np.allclose(d.next_xy, grid.centres()[north])
    with pytest.raises(ConfigError, match="blocked"):
        policy.decide(ROOM, np.zeros(2), seen, now=0.5, blocked=np.zeros(7, dtype=bool))


def test_out_of_view_and_later_samples_change_nothing(policy: Policy) -> None:
    seen = _arc(np.array([1.0, 1.0]), 6.0)
    hidden = Sightings(
        np.r_[seen.t, 6.5], np.r_[seen.xy, [[-4.0, -4.0]]], np.r_[seen.fly, 0], np.r_[seen.in_view, False]
    )
    later = Sightings(
        np.r_[seen.t, 9.0], np.r_[seen.xy, [[-4.0, -4.0]]], np.r_[seen.fly, 0], np.r_[seen.in_view, True]
    )
    base = policy.reward_map(ROOM, seen, now=7.0)
    assert np.array_equal(policy.reward_map(ROOM, hidden, now=7.0), base)
    assert np.array_equal(policy.reward_map(ROOM, later, now=7.0), base)
    assert not np.array_equal(policy.reward_map(ROOM, later, now=9.0), policy.reward_map(ROOM, seen, now=9.0))


def test_decide_runs_without_torch(policy: Policy, repo_root: Path, tmp_path: Path) -> None:
    folder = make_policy(tmp_path, epochs=1)
    code = (
        "import sys, numpy as np; from stages.common.nav.policy import Policy; "
        "from stages.common.nav.observation import SightingStream; "
        "s = SightingStream(); s.add(0.0, [1.0, 1.0]); "
        f"d = Policy.load({str(folder)!r}).decide((8.0, 8.0), np.zeros(2), s.sightings(), now=0.5); "
        "assert 'torch' not in sys.modules, 'torch was imported'; print(len(d.waypoints))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=repo_root, capture_output=True, text=True, check=True
    )
    assert int(out.stdout) >= 1


def test_an_array_no_network_reads_is_refused(tmp_path: Path) -> None:
    import hashlib  # noqa: PLC0415
    import json  # noqa: PLC0415

    from schemas.errors import ArtifactError  # noqa: PLC0415
    from stages.common.nav.policy import POLICY_FILE, WEIGHTS_FILE, read_weights, weights_bytes  # noqa: PLC0415

    folder = make_policy(tmp_path, epochs=1)
    weights = read_weights(folder / WEIGHTS_FILE)
    data = weights_bytes({**weights, "reward/W0": np.zeros((4, 128))})  # a circle network's array
    (folder / WEIGHTS_FILE).write_bytes(data)
    spec = json.loads((folder / POLICY_FILE).read_text())
    spec["files"][WEIGHTS_FILE] = hashlib.sha256(data).hexdigest()
    (folder / POLICY_FILE).write_text(json.dumps(spec))
    with pytest.raises(ArtifactError, match=r"a sightings policy does not use: \['reward/W0'\]"):
        Policy.load(folder)
