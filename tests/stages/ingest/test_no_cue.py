"""An episode whose goal cannot be told (``ambiguous``) has no fly of its goal: it stays in the dataset,
marked, with no ``/stimulus/pose`` (what training skips and counts). The flies shown do not depend on the
outcome: a training trial still shows (and the episode holds) every goal's fly; a test trial with one active
goal showed that goal's only, which then is unknown."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from stages.common.io.episode_io import read_episode, read_manifest
from stages.ingest import IngestConfig, run
from stages.verify import verify_dataset
from tests.stages.ingest.define_files import HEADER4, SessionSpec, write_session

MIDWAY = (-0.5, -0.5)  # as far from end_1 (3, -4) as from end_2 (-4, 3)


def _end_midway(folder: Path, trial: int) -> None:
    """Trial ``trial`` ends midway between the goals, and DeFINE's distance says so."""
    rows = [f"{100.0 + 1.0 + 0.02 * i:.3f},{-4.5 + i * 0.1:g},{-4.5 + i * 0.1:g},45" for i in range(41)]
    (folder / f"player_movement_T{trial:03d}.csv").write_text(HEADER4 + "\n" + "\n".join(rows) + "\n")
    results = (folder / "trial_results.csv").read_text().splitlines()
    fields = results[trial].split(",")
    fields[10] = repr(math.dist(MIDWAY, (3.0, -4.0)))
    results[trial] = ",".join(fields)
    (folder / "trial_results.csv").write_text("\n".join(results) + "\n")


def test_ambiguous_goal_episode_is_kept_marked_and_without_a_fly(tmp_path: Path) -> None:
    raw = tmp_path / "raw"
    folder = write_session(SessionSpec(raw, trials=((1, 0), (1, 1), (2, 1), (2, 0))))
    _end_midway(folder, 2)
    _end_midway(folder, 4)
    (tmp_path / "key").write_text("d" * 64)
    result = run(IngestConfig(raw=raw, out=tmp_path / "ds", key=tmp_path / "key", progress=False))

    manifest = read_manifest(tmp_path / "ds")
    assert result.episodes == 4 and manifest["rejected"] == []
    episodes = {e["trial"]: read_episode(tmp_path / "ds" / e["path"]) for e in manifest["episodes"]}
    ep = episodes[2]
    assert ep.meta["goal_resolution"] == "ambiguous"
    assert ep.meta["active_goal"] is None and ep.meta["active_goal_index"] is None
    stimulus = ep.meta["stimulus"]
    assert stimulus["rows"] == 0 and stimulus["center"] is None
    assert (stimulus["offset"], stimulus["offset_step"]) == (0.0, 0.0)  # the settings' (no jitter keys here)
    assert np.isnan(ep.stimulus_xy).all() and len(ep.t) == 41  # the participant's path is all there
    assert ep.fly_goals == (0, 1) and stimulus["flies_shown"] == "all_goals"  # training: both flies shown
    assert all(len(t) == 41 for t, _ in ep.flies)
    test = episodes[4]
    assert test.meta["goal_resolution"] == "ambiguous" and test.meta["block_name"] == "test"
    assert test.meta["stimulus"]["flies_shown"] == "unknown" and test.flies == () and test.fly_goals == ()
    for other in (1, 3):
        assert episodes[other].meta["stimulus"]["rows"] == len(episodes[other].t)
    assert episodes[3].fly_goals == (1,) and episodes[3].meta["stimulus"]["flies_shown"] == "active_goal"
    report = json.loads((tmp_path / "ds" / "reports" / "ingest_report.json").read_text())
    assert "ambiguous" in json.dumps(report)
    assert verify_dataset(tmp_path / "ds").findings == ()
