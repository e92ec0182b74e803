"""The real DeFINE sample (../shared/define-sample): 10 episodes, goals resolved, no personal data."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from stages.common.io.episode_io import read_episode, read_manifest
from stages.ingest import IngestConfig, run
from stages.verify import verify_dataset
from tests.conftest import SHARED
from tests.stages.ingest.dataset_text import read_dataset_text

FORBIDDEN = ("P_190607133219", "190607133219", "190607", "Onur", "C:\\", "Users\\")


@pytest.fixture(scope="module")
def sample_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    sample = SHARED / "define-sample"
    if not sample.is_dir():
        pytest.skip(f"{sample} not present")
    root = tmp_path_factory.mktemp("sample")
    (root / "key").write_text("0123456789abcdef" * 4 + "\n")  # a fixed key: deterministic pseudonyms
    run(IngestConfig(raw=sample, out=root / "ds", key=root / "key", progress=False))
    return root / "ds"


def test_sample_gives_ten_episodes_with_test_goals_resolved(sample_dataset: Path) -> None:
    manifest = read_manifest(sample_dataset)
    assert manifest["counts"]["episodes"] == 10 and manifest["rejected"] == []
    episodes = [read_episode(sample_dataset / e["path"]) for e in manifest["episodes"]]
    test = [e for e in episodes if e.meta["block_name"] == "test"]
    assert [e.meta["trial"] for e in test] == [6, 7, 8, 9, 10]
    assert all(e.meta["goal_resolution"] == "distance_match" for e in test)
    assert [e.meta["active_goal"] for e in test] == [[3.0, -4.0]] + [[-4.0, 3.0]] * 4
    assert all(e.meta["goal_resolution_error_m"] < 0.05 for e in test)
    assert all(not e.meta["walls_present"] and e.meta["session_complete"] for e in test)


def test_sample_coordinates_and_stimulus(sample_dataset: Path, define_sample: Path) -> None:
    raw = define_sample / "scenario1_keyboard" / "P_190607133219" / "S001" / "player_movement_T010.csv"
    rows = np.loadtxt(raw, delimiter=",", skiprows=1)
    manifest = read_manifest(sample_dataset)
    ep = read_episode(sample_dataset / manifest["episodes"][-1]["path"])
    assert ep.meta["trial"] == 10 and len(ep.t) == len(rows)
    assert np.allclose(ep.t, rows[:, 0] - rows[0, 0], atol=1e-6)
    assert np.allclose(ep.xy, rows[:, 1:3])
    psi = np.radians(90.0 - rows[:, 3])
    assert np.allclose(np.cos(ep.yaw), np.cos(psi)) and np.allclose(np.sin(ep.yaw), np.sin(psi))
    # DeFINE's circle (phase = fly_speed * Time.time) around the active goal, its radius jittered within
    # fly_test_radius +- fly_offset (1.5 +- 0.5 m), and the jitter really there
    rel = ep.stimulus_xy - np.array([-4.0, 3.0])
    phase = np.arctan2(rel[:, 1], rel[:, 0])
    assert np.allclose(np.angle(np.exp(1j * (phase - rows[:, 0]))), 0.0, atol=1e-5)
    radius = np.hypot(rel[:, 0], rel[:, 1])
    assert np.all((radius >= 1.0 - 1e-6) & (radius <= 2.0 + 1e-6)) and np.ptp(radius) > 0.1
    assert ep.meta["stimulus"]["offset"] == 0.5 and ep.meta["stimulus"]["height_range"] == [0.75, 1.25]
    assert ep.meta["path_length_computed"] == pytest.approx(ep.meta["path_length"], abs=0.01)


def test_no_byte_of_the_sample_dataset_holds_personal_data(sample_dataset: Path) -> None:
    text = read_dataset_text(sample_dataset)
    everything = text.everything()
    for marker in FORBIDDEN:
        if marker.isdigit():  # the id's digits as a token of their own, not the fraction of a coordinate
            assert re.search(rf"(?<![0-9.]){marker}", everything) is None, marker
        else:
            assert marker not in everything, marker
    assert re.search(r"(?<![0-9A-Za-z.])32(?![0-9A-Za-z.])", text.summary_texts()) is None  # the exact age
    assert "32" not in text.message_strings()
    assert '"age"' not in everything and "Bachelor" not in everything and "Female" not in everything
    assert not any("log" in name for name in text.names)


def test_sample_dataset_verifies(sample_dataset: Path) -> None:
    result = verify_dataset(sample_dataset)
    assert result.findings == () and result.episodes_checked == 10


def test_rerun_on_the_sample_is_byte_identical(
    sample_dataset: Path, define_sample: Path, tmp_path: Path
) -> None:
    key = sample_dataset.parent / "key"
    run(IngestConfig(raw=define_sample, out=tmp_path / "again", key=key, progress=False))
    first = {p.relative_to(sample_dataset): p.read_bytes() for p in sample_dataset.rglob("*") if p.is_file()}
    second = {
        p.relative_to(tmp_path / "again"): p.read_bytes()
        for p in (tmp_path / "again").rglob("*")
        if p.is_file()
    }
    assert first == second
    assert json.loads(first[Path("manifest.json")])["anonymisation"]["suppressed_participants"] == 1


def test_sample_episodes_carry_every_fly_shown_in_goal_order(sample_dataset: Path) -> None:
    manifest = read_manifest(sample_dataset)
    episodes = [read_episode(sample_dataset / e["path"]) for e in manifest["episodes"]]
    goals = np.array([[3.0, -4.0], [-4.0, 3.0]])
    for ep in episodes:
        training = ep.meta["block_name"] == "training"
        active = ep.meta["active_goal_index"]
        # training shows a fly at both goals (end_1 first, whichever goal the person ended at); the test
        # block, with one_active_goal_in_test, only the active goal's
        assert ep.fly_goals == ((0, 1) if training else (active,))
        assert ep.meta["stimulus"]["flies_shown"] == ("all_goals" if training else "active_goal")
        for goal, (t, xy) in zip(ep.fly_goals, ep.flies, strict=True):
            np.testing.assert_array_equal(t, ep.t)  # reconstructed on every row
            radius = np.hypot(*(xy - goals[goal]).T)
            nominal = 0.75 if training else 1.5
            assert np.all(np.abs(radius - nominal) <= 0.5 + 1e-6)
        # the resolved goal's fly is the /stimulus/pose track, as before
        np.testing.assert_array_equal(ep.flies[ep.fly_goals.index(active)][1], ep.stimulus_xy)
    assert {ep.layout for ep in episodes} == {episodes[0].meta["layout"]}  # one scenario: one layout
    assert re.fullmatch(r"L[0-9a-f]{12}", episodes[0].layout) and episodes[0].room_size_xy == (10.0, 10.0)
    assert manifest["episodes"][0]["messages"] == 3 + 5 * episodes[0].meta["rows"]["kept"]
