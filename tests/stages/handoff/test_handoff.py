"""The handoff's contract: a bundle copied elsewhere verifies with the bundle alone, loads, and catches
one changed byte, one removed and one added file."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from stages.common.io.bagit import CHECKSUMS, check_checksums, write_checksums
from stages.common.io.dataset import open_dataset
from stages.common.io.episode_io import read_episode, read_manifest
from stages.handoff import HandoffConfig, run
from stages.handoff.errors import HandoffConfigError, HandoffInputError
from stages.handoff.foxglove_layout import PATH_SCRIPTS
from stages.handoff.rosbag2 import EPISODE_TOPIC, PATH_TOPIC, TOPICS
from stages.handoff.rosmsgs import PLACEHOLDER_EMAIL
from stages.verify import bundle as verify
from stages.verify.bundle import check_bundle, verify_bundle
from tests.stages.handoff.tiny_dataset import ROWS


def _no_personal_data(_text: str) -> list[str]:
    return []


@pytest.fixture
def copied(rosbag_bundle: Path, tmp_path: Path) -> Path:
    """The bundle copied to another folder: the receiving lab's view (no dataset, no raw data, no key)."""
    return Path(shutil.copytree(rosbag_bundle, tmp_path / "received"))


def test_copied_bundle_verifies_loads_and_reads_with_rosbags(copied: Path, tiny_dataset: Path) -> None:
    result = verify_bundle(copied)
    assert result.findings == () and result.episodes_checked == 4 and result.files_checked > 30
    ds = open_dataset(copied)
    assert ds.is_bundle and len(ds) == 4 and ds.tiers == [1, 2]
    for info in ds.episodes():
        ours = ds.load(info)
        theirs = read_episode(tiny_dataset / info.path)
        np.testing.assert_array_equal(ours.xy, theirs.xy)
        assert ours.meta["tier"] == info.tier
    bag = copied / "rosbag2" / ds.episodes(block="test")[0].episode_id
    with AnyReader([bag]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        poses = [
            reader.deserialize(raw, c.msgtype)
            for c, _, raw in reader.messages()
            if c.topic == "/participant/pose"
        ]
    assert counts["/participant/pose"] == counts["/participant/raw"] == counts["/stimulus/pose"] == ROWS
    assert counts["/tf_static"] == counts["/scene"] == counts["/episode"] == counts["/participant/path"] == 1
    first = read_episode(tiny_dataset / ds.episodes(block="test")[0].path)
    assert poses[0].header.frame_id == "room"
    assert poses[-1].pose.position.x == pytest.approx(first.xy[-1, 0])
    assert poses[-1].header.stamp.sec + poses[-1].header.stamp.nanosec * 1e-9 == pytest.approx(first.t[-1])


def test_one_changed_byte_fails_verify(copied: Path) -> None:
    target = sorted((copied / "episodes").iterdir())[1]
    data = bytearray(target.read_bytes())
    data[len(data) // 2] ^= 0x01
    target.write_bytes(bytes(data))
    findings = check_bundle(copied, _no_personal_data)
    assert len(findings) == 1
    assert str(target) in findings[0] and "changed" in findings[0]


@pytest.mark.parametrize("victim", ["README.md", "rosbag2", "episodes"])
def test_a_removed_file_fails_verify(copied: Path, victim: str) -> None:
    root = copied / victim
    target = root if root.is_file() else sorted(p for p in root.rglob("*") if p.is_file())[0]
    target.unlink()
    findings = check_bundle(copied, _no_personal_data)
    assert findings == [f"{target}: missing (listed in {CHECKSUMS}); copy the bundle again from its source"]


def test_an_extra_file_fails_verify(copied: Path) -> None:
    (copied / "episodes" / "notes.txt").write_text("stray")
    findings = check_bundle(copied, _no_personal_data)
    assert len(findings) == 1 and "notes.txt: extra file not listed" in findings[0]


def test_text_findings_name_the_file(copied: Path) -> None:
    findings = check_bundle(copied, lambda text: ["looks like a date"] if "Datasheets" in text else [])
    assert findings == [
        f"{copied / name}: possible personal data: looks like a date" for name in ("README.md", "index.html")
    ]


def test_rerun_is_byte_identical_and_replaces_only_bundles(tiny_dataset: Path, tmp_path: Path) -> None:
    out = tmp_path / "bundle"
    run(HandoffConfig(tiny_dataset, out, progress=False))
    first = (out / CHECKSUMS).read_bytes()
    (out / "stray.txt").write_text("left over")
    run(HandoffConfig(tiny_dataset, out, progress=False))
    assert (out / CHECKSUMS).read_bytes() == first
    assert check_checksums(out) == []
    assert not list(tmp_path.glob(".tmp-*")), "the staging folder is removed"
    other = tmp_path / "my-notes"
    other.mkdir()
    (other / "keep.txt").write_text("mine")
    with pytest.raises(HandoffInputError, match="is not a bundle"):
        run(HandoffConfig(tiny_dataset, other, progress=False))
    assert (other / "keep.txt").read_text() == "mine"


def test_bundle_holds_only_what_the_manifest_vouches_for(tiny_dataset: Path, tmp_path: Path) -> None:
    dataset = Path(shutil.copytree(tiny_dataset, tmp_path / "dataset"))
    (dataset / "run_record.json").write_text('{"config": {"raw": "/home/someone/study"}}')
    (dataset / ".lock").write_text("")
    out = tmp_path / "bundle"
    result = run(HandoffConfig(dataset, out, progress=False))
    names = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert "run_record.json" not in names and ".lock" not in names
    assert result.files == len(names) - 1  # every file but the checksum manifest itself is listed
    assert (out / "manifest.json").read_bytes() == (dataset / "manifest.json").read_bytes()
    assert read_manifest(out) == read_manifest(dataset)


def test_a_damaged_dataset_is_refused(tiny_dataset: Path, tmp_path: Path) -> None:
    dataset = Path(shutil.copytree(tiny_dataset, tmp_path / "dataset"))
    episode = sorted((dataset / "episodes").iterdir())[0]
    episode.write_bytes(episode.read_bytes()[:-10])
    with pytest.raises(HandoffInputError, match=rf"{episode.name}: SHA-256 .* differs from manifest.json"):
        run(HandoffConfig(dataset, tmp_path / "bundle", progress=False))
    assert not (tmp_path / "bundle").exists()


def test_config_refuses_bad_options(tiny_dataset: Path, tmp_path: Path) -> None:
    with pytest.raises(HandoffConfigError, match="unknown handoff format 'zip'"):
        HandoffConfig(tiny_dataset, tmp_path / "b", formats=("zip",))
    with pytest.raises(HandoffConfigError, match="unknown licence 'GPL'"):
        HandoffConfig(tiny_dataset, tmp_path / "b", licence="GPL")
    with pytest.raises(HandoffConfigError, match=r"and DATASET .* overlap"):
        HandoffConfig(tiny_dataset, tiny_dataset / "bundle")
    assert HandoffConfig(tiny_dataset, tmp_path / "b", formats=("rosbag2",)).formats == ("mcap", "rosbag2")


def test_verify_bundle_fails_on_a_flipped_byte_and_on_planted_personal_data(copied: Path) -> None:
    bag = next((copied / "rosbag2").rglob("*.mcap"))
    data = bytearray(bag.read_bytes())
    data[-40] ^= 0x20
    bag.write_bytes(bytes(data))
    assert [f.split(": ")[0] for f in verify_bundle(copied).findings] == [str(bag)]
    bag.write_bytes(bytes(data[:-40]) + bytes([data[-40] ^ 0x20]) + bytes(data[-39:]))
    assert verify_bundle(copied).ok
    readme = copied / "README.md"
    readme.write_text(readme.read_text() + "\nRecorded by alice@uni.example in /home/alice/study\n")
    write_checksums(copied)  # a re-hashed bundle still may not carry personal data
    found = verify_bundle(copied).findings
    assert {f.split(": possible personal data: ")[1].split(" at ")[0] for f in found} == {
        "e-mail address",
        "posix path",
    }
    assert all(f.startswith(f"{readme}: possible personal data: ") for f in found)


def test_verify_knows_every_topic_and_placeholder_the_handoff_writes() -> None:
    written = {t.name for t in TOPICS.values()} | {EPISODE_TOPIC.name, PATH_TOPIC.name} | set(PATH_SCRIPTS)
    assert written <= set(verify.KNOWN_TOPICS)
    assert verify.PLACEHOLDER_EMAIL == PLACEHOLDER_EMAIL


def test_bags_written_by_two_workers_are_the_same_bytes(
    tiny_dataset: Path, rosbag_bundle: Path, tmp_path: Path
) -> None:
    out = tmp_path / "bundle"
    result = run(HandoffConfig(tiny_dataset, out, formats=("rosbag2",), workers=2, progress=False))
    assert result.bags == 4
    assert (out / CHECKSUMS).read_bytes() == (rosbag_bundle / CHECKSUMS).read_bytes()


def test_a_published_contact_address_is_not_a_finding(tiny_dataset: Path, tmp_path: Path) -> None:
    out = tmp_path / "bundle"
    run(
        HandoffConfig(
            tiny_dataset, out, contact="data-desk@lab.example", maintainer="Jane Roe's lab", progress=False
        )
    )
    assert "Contact: data-desk@lab.example." in (out / "README.md").read_text()
    assert verify_bundle(out).ok
