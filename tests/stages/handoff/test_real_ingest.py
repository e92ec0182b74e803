"""The handoff of what ``miracle ingest`` really writes (a small simulated study): rosbag2 and verify."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

from rosbags.highlevel import AnyReader

from stages.common.io.dataset import open_dataset
from stages.handoff import HandoffConfig, run
from stages.handoff.card import SECTIONS
from stages.ingest import IngestConfig
from stages.ingest import run as ingest
from stages.simulate import SimulateConfig
from stages.simulate import run as simulate
from stages.verify import VerifyConfig
from stages.verify import run as verify


def test_ingested_study_bundles_verifies_and_replays(tmp_path: Path) -> None:
    raw, truth, key = tmp_path / "raw", tmp_path / "truth.json", tmp_path / "key"
    simulate(
        SimulateConfig(
            out=raw, truth_out=truth, participants=2, seed=1, n_training=2, n_testing=2, progress=False
        )
    )
    key.write_text("d" * 64)
    ingest(IngestConfig(raw=raw, out=tmp_path / "dataset", key=key, truth=truth, progress=False))
    bundle = tmp_path / "bundle"
    run(HandoffConfig(tmp_path / "dataset", bundle, formats=("rosbag2",), progress=False))
    received = Path(shutil.copytree(bundle, tmp_path / "lab" / "bundle"))
    shutil.rmtree(tmp_path / "dataset")
    shutil.rmtree(raw)
    key.unlink()
    result = verify(VerifyConfig(received, progress=False))
    assert result.findings == () and result.episodes_checked == 8
    ds = open_dataset(received)
    info = ds.episodes(block="test")[0]
    ep = ds.load(info)
    with AnyReader([received / "rosbag2" / info.episode_id]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        scene = next(reader.deserialize(r, c.msgtype) for c, _, r in reader.messages() if c.topic == "/scene")
    assert counts["/participant/pose"] == len(ep.t) == info.rows
    assert counts["/stimulus/pose"] == int(ep.meta["stimulus"]["rows"])
    assert {m.ns for m in scene.markers} >= {"goals", "start"}
    card = (received / "README.md").read_text()
    assert f"{len(ds)} episodes of 2 participants (simulated)" in card
    assert re.findall(r"^## (.+)$", card, flags=re.MULTILINE) == list(SECTIONS)
    assert not re.search(r"\b(None|nan|TODO|null)\b", card)
    changelog = (received / "CHANGELOG.md").read_text()  # the version history comes from the ingest reports
    assert "## 3.0.0" in changelog and "first ingest: 2 sessions of 2 participants" in changelog
