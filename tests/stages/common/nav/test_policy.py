"""The policy artifact (here the circle-cue kind, planning to a point) loads with numpy alone, plans to the
stimulus, and refuses tampering; the sightings kind's decide() is test_decide.py."""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from schemas.errors import ArtifactError, ConfigError
from stages.common.nav.policy import POLICY_FILE, WEIGHTS_FILE, Policy, read_weights, weights_bytes
from tests.stages.common.nav.policy_fixtures import make_policy

ROOM = (10.0, 10.0)


@pytest.fixture(scope="module")
def policy_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_policy(tmp_path_factory.mktemp("policy"), features="circle")


@pytest.fixture
def copy(policy_dir: Path, tmp_path: Path) -> Path:
    return Path(shutil.copytree(policy_dir, tmp_path / "p"))


def test_loads_without_torch(policy_dir: Path, repo_root: Path) -> None:
    code = (
        "import sys; from stages.common.nav.policy import Policy; import numpy as np; "
        f"p = Policy.load({str(policy_dir)!r}); w = p.plan((10.0, 10.0), np.zeros(2), np.array([3.0, 3.0])); "
        "assert 'torch' not in sys.modules, 'torch was imported'; print(len(w))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=repo_root, capture_output=True, text=True, check=True
    )
    assert int(out.stdout) >= 2


def test_greedy_plans_reach_the_stimulus(policy_dir: Path) -> None:
    policy = Policy.load(policy_dir)
    rng = np.random.default_rng(7)
    reached = 0
    for _ in range(20):
        start, stim = rng.uniform(-4.5, 4.5, 2), rng.uniform(-4.0, 4.0, 2)
        path = policy.plan(ROOM, start, stim)
        assert np.allclose(path[0], policy.grid(ROOM).centres()[policy.grid(ROOM).state_of(start)])
        steps = np.abs(np.diff(path, axis=0)).max(axis=1)
        assert np.allclose(steps, 0.5)  # one cell per move, diagonals included (10 m / 20 cells)
        reached += np.abs(path[-1] - stim).max() <= 0.75
    assert reached >= 16


def test_plan_in_another_room_and_sampling(policy_dir: Path) -> None:
    policy = Policy.load(policy_dir)
    room = (6.0, 8.0)
    path = policy.plan(room, np.array([-2.5, -3.5]), np.array([2.0, 3.0]))
    assert np.all(np.abs(path) <= np.array(room) / 2)
    assert policy.reward_map(room, np.array([2.0, 3.0])).shape == (20, 15)  # 20 cells on the longer side
    a = policy.plan(room, np.zeros(2), np.array([2.0, 3.0]), temperature=1.0, rng=np.random.default_rng(3))
    b = policy.plan(room, np.zeros(2), np.array([2.0, 3.0]), temperature=1.0, rng=np.random.default_rng(3))
    assert np.array_equal(a, b)
    assert len(policy.plan(room, np.zeros(2), np.array([4.0, 4.0]), max_steps=2)) <= 2
    with pytest.raises(ConfigError, match="rng"):
        policy.plan(room, np.zeros(2), np.zeros(2), temperature=1.0)


def test_reward_map_peaks_near_the_stimulus(policy_dir: Path) -> None:
    policy = Policy.load(policy_dir)
    stim = np.array([2.2, -1.7])
    rmap = policy.reward_map(ROOM, stim)
    iy, ix = np.unravel_index(np.argmax(rmap), rmap.shape)
    assert np.abs(policy.grid(ROOM).centres()[iy * 20 + ix] - stim).max() <= 1.0


def test_tampered_weights_refused(copy: Path) -> None:
    data = bytearray((copy / WEIGHTS_FILE).read_bytes())
    data[-100] ^= 0xFF
    (copy / WEIGHTS_FILE).write_bytes(bytes(data))
    with pytest.raises(ArtifactError, match=r"reward\.npz does not match its sha256"):
        Policy.load(copy)


def test_wrong_version_and_missing_files_refused(copy: Path) -> None:
    spec = json.loads((copy / POLICY_FILE).read_text())
    (copy / POLICY_FILE).write_text(json.dumps({**spec, "format_version": 99}))
    with pytest.raises(ArtifactError, match="format_version 99"):
        Policy.load(copy)
    (copy / POLICY_FILE).write_text(json.dumps({**spec, "format_version": 2}))
    with pytest.raises(ArtifactError, match="an older policy: re-train with `miracle train` and re-export"):
        Policy.load(copy)
    (copy / POLICY_FILE).write_text(json.dumps(spec))
    (copy / WEIGHTS_FILE).unlink()
    with pytest.raises(ArtifactError, match=r"reward\.npz listed in policy\.json is missing"):
        Policy.load(copy)
    (copy / POLICY_FILE).unlink()
    with pytest.raises(ArtifactError, match=r"no policy\.json"):
        Policy.load(copy)


def test_bad_shapes_refused(copy: Path) -> None:
    weights = read_weights(copy / WEIGHTS_FILE)
    weights["reward/W0"] = weights["reward/W0"][:3]
    data = weights_bytes(weights)
    (copy / WEIGHTS_FILE).write_bytes(data)
    spec = json.loads((copy / POLICY_FILE).read_text())
    spec["files"][WEIGHTS_FILE] = hashlib.sha256(data).hexdigest()
    (copy / POLICY_FILE).write_text(json.dumps(spec))
    with pytest.raises(ArtifactError, match=r"reward/W0 has shape \(3, 128\)"):
        Policy.load(copy)


def test_pickled_weights_refused(copy: Path) -> None:
    np.save(copy / "evil.npy", np.array([{"a": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(ArtifactError, match="not a readable npz"):
        read_weights(copy / "evil.npy")


def test_weights_bytes_are_deterministic() -> None:
    arrays = {"b": np.arange(3.0), "a": np.eye(2)}
    assert weights_bytes(arrays) == weights_bytes(dict(reversed(arrays.items())))
