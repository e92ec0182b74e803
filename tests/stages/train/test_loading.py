"""An episode without a usable cue (an ``ambiguous`` goal: no fly) is left out with its reason."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from stages.common.io.episode_io import read_manifest, write_episode
from stages.train.loading import load_demos
from tests.stages.handoff.tiny_dataset import PARTICIPANTS, _episode, make_dataset


def test_an_episode_without_a_fly_is_left_out_and_counted(tmp_path: Path) -> None:
    ds = make_dataset(tmp_path / "ds", tiers={"training": 2, "test": 1}, flies=True)
    entry = read_manifest(ds)["episodes"][1]
    data = _episode(PARTICIPANTS[0], entry["trial"], entry["block"], bend=0.5)  # no fly shown (unknown)
    meta = {**data.meta, "goal_resolution": "ambiguous", "active_goal": None, "active_goal_index": None}
    meta["stimulus"] = {**meta["stimulus"], "center": None, "rows": 0}
    write_episode(
        ds / entry["path"],
        dataclasses.replace(data, meta=meta, stimulus_xy=np.full_like(data.stimulus_xy, np.nan)),
    )
    demos, grid, excluded = load_demos(ds, cells=20, dt=0.1, workers=1, progress=False)
    assert len(demos) == 3 and grid.nx == 20
    assert [e.reason for e in excluded] == ["no stimulus samples to observe (goal_resolution ambiguous)"]
    assert excluded[0].episode == meta["episode_id"]
