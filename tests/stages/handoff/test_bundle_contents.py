"""What a bundle adds for a receiving lab: splits, field info and statistics, citation, version, tiers."""

from __future__ import annotations

import io
import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from ruamel.yaml import YAML

from stages.common.io.bagit import write_checksums
from stages.common.io.dataset import FRAME_COLUMNS, open_dataset, read_episode_meta, step_features
from stages.common.io.episode_io import read_manifest
from stages.common.io.hashing import sha256_file
from stages.common.io.splits import layout_of, participant_folds
from stages.common.io.splits_file import splits_record
from stages.handoff import HandoffConfig, run
from stages.handoff.errors import HandoffConfigError, HandoffInputError
from stages.handoff.figures import clipped_texts, paths_figure
from stages.handoff.rosmsgs import ROS_DISTRO
from stages.verify.bundle import check_bundle
from tests.stages.handoff.tiny_dataset import make_dataset


def _json(path: Path) -> Any:
    return json.loads(path.read_text(encoding="utf-8"))


def _empty_values(value: Any, where: str = "") -> list[str]:
    """Every null or empty-string value inside ``value`` (a field that says nothing)."""
    if value is None or value == "":
        return [where]
    if isinstance(value, dict):
        return [w for k, v in value.items() for w in _empty_values(v, f"{where}/{k}")]
    if isinstance(value, list):
        return [w for i, v in enumerate(value) for w in _empty_values(v, f"{where}/{i}")]
    return []


def test_splits_travel_from_the_dataset_into_the_bundle(tiered_bundle: Path, rosbag_bundle: Path) -> None:
    dataset = tiered_bundle.parent / "dataset"
    assert (tiered_bundle / "splits.json").read_bytes() == (dataset / "splits.json").read_bytes()
    # a dataset that never went through `miracle tiers`: the handoff computes the same record
    computed = _json(rosbag_bundle / "splits.json")
    episodes = read_manifest(rosbag_bundle)["episodes"]
    layouts = [layout_of(read_episode_meta(rosbag_bundle / e["path"])) for e in episodes]
    assert computed == splits_record(episodes, 5, layouts=layouts)
    assert computed["grouped_by"] == "participant" and computed["layouts"] == 1  # both share one layout
    by_split = _json(rosbag_bundle / "info.json")["counts"]["episodes_by_split"]
    assert sum(by_split.values()) == len(read_manifest(rosbag_bundle)["episodes"])  # counted from it too
    ds = open_dataset(tiered_bundle)
    assert {i.participant for i in ds.episodes(split="test")} == set(computed["recommended"]["test"])


def test_info_describes_every_frame_column_and_counts_the_data(tiered_bundle: Path) -> None:
    info = _json(tiered_bundle / "info.json")
    ds = open_dataset(tiered_bundle)
    frames = ds.frames()
    frame_columns = [c for c in frames.columns if c not in ("episode_id", "participant", "block", "tier")]
    assert set(info["features"]) == set(frame_columns) and set(FRAME_COLUMNS) <= set(frame_columns)
    for feature in info["features"].values():
        assert {"dtype", "shape", "unit", "frame", "description"} <= set(feature) and feature["description"]
    assert info["features"]["x"]["unit"] == "m" and info["features"]["yaw"]["unit"] == "rad"
    counts = info["counts"]
    manifest = read_manifest(tiered_bundle)
    assert counts["episodes"] == len(manifest["episodes"]) and counts["frames"] == len(frames)
    assert counts["episodes_by_tier"] == {"1": 2, "2": 2}
    assert sum(counts["episodes_by_split"].values()) == counts["episodes"]
    dt = np.concatenate([np.diff(g["t"].to_numpy()) for _, g in frames.groupby("episode_id")])
    interval = info["sampling"]["interval_s"]
    assert interval["count"] == len(dt) and interval["quantiles"]["q50"] == pytest.approx(np.median(dt))
    assert info["sampling"]["rate_hz_at_median_interval"] == pytest.approx(1 / np.median(dt))


def test_stats_are_the_statistics_of_what_the_reader_loads(tiered_bundle: Path) -> None:
    stats = _json(tiered_bundle / "stats.json")
    ds = open_dataset(tiered_bundle)
    frames = ds.frames()
    for column in ("t", "x", "y", "yaw", "stimulus_x", "row_index"):
        values = frames[column].to_numpy(dtype=float)
        entry = stats["features"][column]
        assert entry["mean"] == pytest.approx(values.mean(), rel=1e-8, abs=1e-12)
        assert entry["std"] == pytest.approx(values.std(), rel=1e-8, abs=1e-12)
        assert (entry["min"], entry["max"]) == pytest.approx((values.min(), values.max()))
        assert entry["quantiles"]["q95"] == pytest.approx(np.quantile(values, 0.95))
    actions = np.concatenate([step_features(ds.load(i))[1] for i in ds.episodes()])
    assert stats["action"]["speed"]["mean"] == pytest.approx(float(actions[:, 0].mean()), rel=1e-6)
    assert stats["features"]["stimulus_reconstructed"]["share_true"] == 1.0


def test_citation_version_and_changelog_agree(tiered_bundle: Path, tmp_path: Path) -> None:
    cff = YAML(typ="safe").load(io.StringIO((tiered_bundle / "CITATION.cff").read_text()))
    bundle = _json(tiered_bundle / "bundle.json")
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "dataset"
    assert cff["version"] == bundle["dataset_version"] == "3.0.0"  # format 3, one ingest batch
    paper = cff["preferred-citation"]
    assert paper["title"].startswith("MIRACLE: Inverse Reinforcement and Curriculum Learning")
    assert [a["family-names"] for a in paper["authors"]] == ["Gunukula", "Tiwari", "Bera"]
    assert cff["references"][0]["title"].startswith("DeFINE")
    changelog = (tiered_bundle / "CHANGELOG.md").read_text()
    assert "\n## 3.0.0\n\n- 4 episodes of 2 participants, episode format version 3" in changelog
    assert "Dataset version 3.0.0" in (tiered_bundle / "README.md").read_text()
    dataset = tiered_bundle.parent / "dataset"
    run(HandoffConfig(dataset, tmp_path / "b", dataset_version="2.0.1", progress=False))
    assert YAML(typ="safe").load((tmp_path / "b" / "CITATION.cff").read_text())["version"] == "2.0.1"
    with pytest.raises(HandoffConfigError, match=r"MAJOR\.MINOR\.PATCH"):
        HandoffConfig(dataset, tmp_path / "c", dataset_version="2.0")


def test_tier_is_the_manifest_s_everywhere_and_nothing_is_always_empty(tiered_bundle: Path) -> None:
    manifest = read_manifest(tiered_bundle)
    for entry in manifest["episodes"]:
        meta = read_episode_meta(tiered_bundle / entry["path"])
        assert "tier" not in meta  # the episode record carries no tier: manifest.json is authoritative
        bag = tiered_bundle / "rosbag2" / Path(entry["path"]).stem
        yaml = YAML(typ="safe").load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        assert json.loads(yaml["custom_data"]["miracle.episode"])["tier"] == entry["tier"]
        assert yaml["ros_distro"] == ROS_DISTRO
        with AnyReader([bag]) as reader:
            conns = [c for c in reader.connections if c.topic == "/episode"]
            ((conn, _, raw),) = list(reader.messages(connections=conns))
            message = reader.deserialize(raw, conn.msgtype)
        assert (
            message.tier == str(entry["tier"]) and json.loads(message.metadata_json)["tier"] == entry["tier"]
        )
    bundle = _json(tiered_bundle / "bundle.json")
    assert bundle["rosbag2"]["ros_distro"] == ROS_DISTRO
    for name in ("bundle.json", "info.json", "splits.json"):
        assert _empty_values(_json(tiered_bundle / name)) == [] or name == "info.json"
    assert [
        w for w in _empty_values(_json(tiered_bundle / "info.json")) if not w.endswith(("/unit", "/frame"))
    ] == []


def test_the_episode_channel_matches_the_record(tiered_bundle: Path) -> None:
    path = sorted((tiered_bundle / "episodes").iterdir())[0]
    with path.open("rb") as handle:
        (message,) = [
            json.loads(m.data) for _, c, m in make_reader(handle).iter_messages(topics=["/episode"])
        ]
    assert json.loads(message["metadata_json"]) == read_episode_meta(path)


def test_simulated_card_states_the_simulator_and_no_false_sentence(
    tiered_bundle: Path, tmp_path: Path
) -> None:
    simulated = (tiered_bundle / "README.md").read_text()
    dataset = tiered_bundle.parent / "dataset"
    run(HandoffConfig(dataset, tmp_path / "recorded", origin="recorded", progress=False))
    recorded = (tmp_path / "recorded" / "README.md").read_text()
    assert "`miracle simulate --participants 2 --seed 7`" in simulated
    assert "raw logs hold personal data" not in simulated and "raw logs hold personal data" in recorded
    assert _json(tiered_bundle / "bundle.json")["simulation"]["seed"] == 7
    for card in (simulated, recorded):
        assert "JSON-encoded string" in card and "json.loads" in card  # the metadata values' encoding
        assert "**Blocks are not splits.**" in card and "`splits.json`" in card
        assert "No contact was given" in card or "Contact:" in card
        assert "`pip install reader/dist/miracle_reader-" in card and "CITATION.cff" in card
    assert "| property | value |" in recorded


def test_a_wrong_simulation_marker_is_refused(tmp_path: Path) -> None:
    dataset = make_dataset(tmp_path / "dataset")
    (tmp_path / "marker.json").write_text('{"format": "something else"}')
    with pytest.raises(HandoffInputError, match="not a `miracle simulate` marker"):
        run(HandoffConfig(dataset, tmp_path / "b", simulation=tmp_path / "marker.json", progress=False))


def test_no_text_of_the_paths_figure_is_cut_off(tiered_bundle: Path) -> None:
    manifest = read_manifest(tiered_bundle)
    metas = [read_episode_meta(tiered_bundle / e["path"]) for e in manifest["episodes"]]
    fig = paths_figure(tiered_bundle, manifest, metas)
    assert clipped_texts(fig) == []
    fig.axes[0].set_ylabel("a label far too long to fit beside the panel " * 4)  # the check can fail
    assert clipped_texts(fig)


def test_verify_checks_the_shipped_reader_against_this_version(tiered_bundle: Path, tmp_path: Path) -> None:
    copy = Path(shutil.copytree(tiered_bundle, tmp_path / "copy"))
    assert check_bundle(copy, lambda _text: []) == []
    source = copy / "reader" / "miracle_reader" / "episode.py"
    source.write_text(source.read_text() + "# changed\n")
    write_checksums(copy)  # fixity alone would now pass
    assert check_bundle(copy, lambda _text: []) == [
        f"{source}: differs from this MIRACLE version's reader; rebuild the bundle"
    ]
    source.write_bytes((tiered_bundle / "reader" / "miracle_reader" / "episode.py").read_bytes())
    (wheel,) = (copy / "reader" / "dist").iterdir()
    wheel.write_bytes(b"not a zip")
    write_checksums(copy)
    assert [f.split(": ", 1)[1][:22] for f in check_bundle(copy, lambda _text: [])] == [
        "not a readable wheel ("
    ]


def _with_splits(dataset: Path, record: dict[str, Any]) -> None:
    """``record`` as the dataset's splits.json, listed with its new hash (as if written so)."""
    (dataset / "splits.json").write_text(json.dumps(record))
    manifest = _json(dataset / "manifest.json")
    for report in manifest["reports"]:
        if report["path"] == "splits.json":
            report["sha256"] = sha256_file(dataset / "splits.json")
    (dataset / "manifest.json").write_text(json.dumps(manifest))


def test_stale_splits_are_refused(tiered_bundle: Path, tmp_path: Path) -> None:
    dataset = Path(shutil.copytree(tiered_bundle.parent / "dataset", tmp_path / "dataset"))
    record = _json(dataset / "splits.json")
    stale = json.loads(json.dumps(record))
    stale["folds"][0]["participants"] = ["p-000000000000"]  # as if sessions had been added since
    _with_splits(dataset, stale)
    with pytest.raises(HandoffInputError, match=r"splits\.json: its folds do not hold exactly"):
        run(HandoffConfig(dataset, tmp_path / "b", progress=False))
    # format 1 (sorted pseudonyms round-robin: shares layouts between train and test) is not shipped
    people = sorted({e["participant"] for e in read_manifest(dataset)["episodes"]})
    old = {k: v for k, v in record.items() if k not in ("grouped_by", "fold_seed", "layouts")}
    old = {k: v for k, v in old.items() if k != "participants_without_layout"} | {"format_version": 1}
    old["folds"] = [
        {"fold": i, "participants": f, "episodes": 2} for i, f in enumerate(participant_folds(people, 2))
    ]
    _with_splits(dataset, old)
    with pytest.raises(HandoffInputError, match=r"splits\.json: format 1 .* run `miracle tiers`"):
        run(HandoffConfig(dataset, tmp_path / "b", progress=False))


def test_cli_takes_the_version_and_the_simulator_marker(
    tiered_bundle: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from pipeline.cli import main  # noqa: PLC0415

    dataset, marker = (
        tiered_bundle.parent / "dataset",
        tiered_bundle.parent / "raw" / ".miracle-simulate.json",
    )
    out = tmp_path / "b"
    argv = ["handoff", str(dataset), "--out", str(out), "--dataset-version", "2.1.3", "--no-progress"]
    assert main([*argv, "--simulation", str(marker), "--origin", "simulated"]) == 0
    assert (
        _json(out / "bundle.json")["dataset_version"] == "2.1.3"
        and "--seed 7" in (out / "README.md").read_text()
    )
    assert main(["handoff", str(dataset), "--out", str(tmp_path / "c"), "--dataset-version", "v2"]) == 2
    assert "MAJOR.MINOR.PATCH" in capsys.readouterr().err
