"""The loader labs use: open a dataset or bundle, filter, numpy / pandas / PyTorch views."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from stages.common.io.dataset import (
    ACTION_NAMES,
    FRAME_COLUMNS,
    STATE_NAMES,
    ReaderError,
    open_dataset,
    step_features,
)
from stages.common.io.episode_io import Episode, read_episode
from stages.handoff import HandoffConfig, run
from tests.stages.handoff.tiny_dataset import DT, PARTICIPANTS, ROWS, make_dataset


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_dataset(tmp_path_factory.mktemp("loader") / "dataset", {"training": 1, "test": 2})


def test_filters_by_tier_participant_and_block(dataset: Path) -> None:
    ds = open_dataset(dataset)
    assert not ds.is_bundle and len(ds) == 4
    assert ds.participants == list(PARTICIPANTS) and ds.tiers == [1, 2]
    assert [i.trial for i in ds.episodes(tier=2)] == [2, 2]
    assert ds.episodes(block="test") == ds.episodes(block=2) == ds.episodes(tier=[2])
    only = ds.episodes(participant=PARTICIPANTS[1], block="training")
    assert [i.episode_id for i in only] == [f"{PARTICIPANTS[1]}_S001_T001"]
    assert ds.episodes(participant="p-000000000000") == []
    assert len(ds.episodes(block=["training", "test"])) == 4


def test_episode_as_numpy_and_dataframe(dataset: Path) -> None:
    ds = open_dataset(dataset)
    info = ds.episodes(tier=1)[0]
    ep = ds.load(info)
    assert ep.xy.shape == (ROWS, 2) and ep.meta["tier"] == 1 and ep.meta["block_name"] == "training"
    df = ds.frame(info.episode_id)
    raw_columns = ["raw_time", "raw_pos_x", "raw_pos_z", "raw_rot_y", "raw_Sound On", "raw_Lights On"]
    assert list(df.columns) == [*FRAME_COLUMNS, *raw_columns, "repaired"]
    np.testing.assert_allclose(df[["x", "y"]].to_numpy(), ep.xy)
    strict = read_episode(dataset / info.path)  # the project's strict reader agrees on every array
    np.testing.assert_array_equal(ep.xy, strict.xy)
    np.testing.assert_array_equal(ep.stimulus_xy, strict.stimulus_xy)
    np.testing.assert_allclose(ep.yaw, strict.yaw, atol=1e-12)
    assert df["stimulus_reconstructed"].tolist() == np.isfinite(strict.stimulus_xy).all(axis=1).tolist()
    assert df["raw_time"].iloc[3] == "0.150" and df["row_index"].iloc[3] == 4  # the source text, kept
    np.testing.assert_allclose(df["raw_pos_x"].astype(float), ep.xy[:, 0], atol=5e-5)
    assert (df["repaired"] == "").all()
    assert df.attrs["episode"]["participant"] == info.participant
    assert ds.meta(info) == ep.meta
    stacked = ds.frames(ds.episodes(block="test"))
    assert len(stacked) == 2 * ROWS and set(stacked["tier"]) == {2}


def test_step_features_follow_the_documented_equations() -> None:
    t = np.array([0.0, 0.5, 1.5])
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]])
    yaw = np.array([3.0, -3.0, np.pi / 2])
    stim = np.array([[2.0, 0.0], [np.nan, np.nan], [0.0, 0.0]])
    states, actions = step_features(Episode(Path("x"), {}, t, xy, yaw, stim, np.arange(3), {}, [""] * 3))
    assert states.shape == (2, len(STATE_NAMES)) and actions.shape == (2, len(ACTION_NAMES))
    np.testing.assert_allclose(states[0], [0, 0, np.cos(3.0), np.sin(3.0), 2.0, 0.0, 1.0], rtol=1e-6)
    np.testing.assert_allclose(states[1, 4:], [0.0, 0.0, 0.0])  # unknown stimulus: zero offset, flag 0
    np.testing.assert_allclose(actions[:, 0], [2.0, 2.0], rtol=1e-6)  # |dxy| / dt
    np.testing.assert_allclose(actions[0, 1], (2 * np.pi - 6.0) / 0.5, rtol=1e-5)  # wrapped turn, not -6 / dt


def test_torch_steps_feed_a_dataloader(dataset: Path) -> None:
    torch = pytest.importorskip("torch")
    ds = open_dataset(dataset)
    steps = ds.torch_steps(tier=1)
    assert len(steps) == 2 * (ROWS - 1) and steps.episode_ids == [i.episode_id for i in ds.episodes(tier=1)]
    state, action = steps[0]
    assert state.dtype == torch.float32 and state.shape == (len(STATE_NAMES),) and action.shape == (2,)
    batch = next(iter(torch.utils.data.DataLoader(steps, batch_size=8, shuffle=False)))
    assert batch[0].shape == (8, len(STATE_NAMES))
    ep = read_episode(dataset / ds.episodes(tier=1)[0].path)
    assert float(action[0]) == pytest.approx(np.linalg.norm(ep.xy[1] - ep.xy[0]) / DT, rel=1e-5)


def test_a_bundle_opens_like_a_dataset(dataset: Path, tmp_path: Path) -> None:
    bundle = tmp_path / "bundle"
    run(HandoffConfig(dataset, bundle, progress=False))
    ds = open_dataset(bundle)
    assert ds.is_bundle and "bundle" in repr(ds)
    assert [i.path for i in ds.episodes()] == [i.path for i in open_dataset(dataset).episodes()]


def test_a_changed_episode_is_refused(dataset: Path, tmp_path: Path) -> None:
    copy = Path(shutil.copytree(dataset, tmp_path / "copy"))
    ds = open_dataset(copy)
    info = ds.episodes()[0]
    path = copy / info.path
    data = bytearray(path.read_bytes())
    data[100] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(ReaderError, match=rf"{info.episode_id}.mcap: SHA-256 differs from manifest.json"):
        ds.load(info)
    with pytest.raises(ReaderError, match=r"no episode 'nope' in manifest\.json"):
        ds.load("nope")


def test_check_reports_fixity_of_a_dataset_and_a_bundle(dataset: Path, tmp_path: Path) -> None:
    copy = Path(shutil.copytree(dataset, tmp_path / "copy"))
    bundle = tmp_path / "bundle"
    run(HandoffConfig(copy, bundle, progress=False))
    assert open_dataset(copy).check() == [] and open_dataset(bundle).check() == []
    for root in (copy, bundle):
        victim = sorted((root / "episodes").iterdir())[0]
        victim.write_bytes(victim.read_bytes() + b"x")
    (bundle / "LICENSE.md").unlink()
    dataset_findings, bundle_findings = open_dataset(copy).check(), open_dataset(bundle).check()
    assert len(dataset_findings) == 1 and "SHA-256 differs from manifest.json" in dataset_findings[0]
    assert len(bundle_findings) == 2 and any("LICENSE.md: missing" in f for f in bundle_findings)
