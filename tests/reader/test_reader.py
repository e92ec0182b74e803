"""The standalone reader (``reader/miracle_reader``): the episode contract, strictness, no project imports."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import miracle_reader
import numpy as np
import pytest
from mcap.writer import CompressionType, Writer
from miracle_reader import ReaderError, decode_episode, open_dataset

import schemas
from schemas.errors import ArtifactError
from stages.common.io.episode_io import (
    CHANNELS,
    FORMAT_VERSION,
    FlyRows,
    encode_episode,
    read_episode,
    read_mcap,
)
from stages.common.io.splits import layout_of, participant_folds
from stages.common.io.splits_file import splits_record
from tests.stages.common.io.test_episode_io import _data
from tests.stages.handoff.tiny_dataset import PARTICIPANTS, make_dataset


def test_reader_knows_this_format_and_its_channels() -> None:
    assert FORMAT_VERSION in miracle_reader.FORMAT_VERSIONS
    assert {t: (n, m) for t, n, m in CHANNELS} == miracle_reader.CHANNELS


def test_decoded_like_the_strict_reader(tmp_path: Path) -> None:
    data = _data()
    blob = encode_episode(data)
    ep = decode_episode(blob, tmp_path / "e.mcap")
    (tmp_path / "e.mcap").write_bytes(blob)
    strict = read_episode(tmp_path / "e.mcap")
    np.testing.assert_array_equal(ep.t, strict.t)
    np.testing.assert_array_equal(ep.xy, strict.xy)
    np.testing.assert_array_equal(ep.stimulus_xy, strict.stimulus_xy)
    np.testing.assert_allclose(ep.yaw, strict.yaw, atol=1e-12)
    assert ep.meta == strict.meta and ep.stimulus_reconstructed.tolist() == [False] * 5 + [True] * 45
    assert ep.raw == {c: [row[k] for row in data.raw_texts] for k, c in enumerate(data.raw_columns)}
    assert ep.row_index.tolist() == data.row_index.tolist()
    assert ep.repaired == [",".join(sorted(r)) for r in data.repaired]


def _rewrite(blob: bytes, path: Path, change, meta_change=None) -> bytes:  # type: ignore[no-untyped-def]
    """The episode's records written again by mcap's own Writer, each message's JSON passed to ``change``
    and the metadata values updated with ``meta_change``."""
    contents = read_mcap(_write(path, blob))
    out = path.with_suffix(".b.mcap")
    with out.open("wb") as handle:
        writer = Writer(handle, compression=CompressionType.NONE)
        writer.start()
        ids = {s.id: writer.register_schema(s.name, s.encoding, s.data) for s in contents.schemas.values()}
        chans = {
            c.id: writer.register_channel(c.topic, c.message_encoding, ids[c.schema_id], c.metadata)
            for c in contents.channels.values()
        }
        for m in contents.messages:
            topic = contents.channels[m.channel_id].topic
            writer.add_message(chans[m.channel_id], m.log_time, change(topic, m.data), m.publish_time)
        for record in contents.metadata:
            writer.add_metadata(record.name, {**record.metadata, **(meta_change or {})})
        writer.finish()
    return out.read_bytes()


def _write(path: Path, blob: bytes) -> Path:
    path.write_bytes(blob)
    return path


def test_other_json_spellings_and_mcap_layouts_read_the_same(tmp_path: Path) -> None:
    blob = encode_episode(_data())
    fast = decode_episode(blob, tmp_path / "a.mcap")

    def spaced(topic: str, data: bytes) -> bytes:  # valid JSON, not the writer's exact bytes
        return json.dumps(json.loads(data), indent=1).encode()

    slow = decode_episode(_rewrite(blob, tmp_path / "a.mcap", spaced), tmp_path / "b.mcap")
    np.testing.assert_array_equal(slow.xy, fast.xy)
    np.testing.assert_array_equal(slow.stimulus_xy, fast.stimulus_xy)
    assert slow.raw == fast.raw and slow.repaired == fast.repaired and slow.meta == fast.meta


@pytest.mark.parametrize(
    ("change", "error"),
    [
        (lambda t, d: d.replace(b'"sec":0,"nsec":20000000', b'"sec":0,"nsec":20000001'), "timestamp differs"),
        (
            lambda t, d: d.replace(b'"x":', b'"X":') if t == "/participant/pose" else d,
            "not a foxglove.PoseInFrame",
        ),
        (
            lambda t, d: d.replace(b'"fields"', b'"f"') if t == "/participant/raw" else d,
            "not a miracle.RawRow",
        ),
        (lambda t, d: d[:-1] if t == "/participant/pose" else d, "not JSON"),
    ],
)
def test_broken_messages_are_refused(tmp_path: Path, change, error: str) -> None:  # type: ignore[no-untyped-def]
    blob = _rewrite(encode_episode(_data()), tmp_path / "a.mcap", change)
    with pytest.raises(ReaderError, match=error):
        decode_episode(blob, tmp_path / "b.mcap")


def test_damaged_files_name_the_file(tmp_path: Path) -> None:
    blob = encode_episode(_data())
    flipped = bytearray(blob)
    flipped[len(blob) // 3] ^= 0x40
    for bad in (bytes(flipped), blob[: len(blob) // 2], b"not an mcap"):
        with pytest.raises(ReaderError, match=r"e\.mcap: (damaged|not an) MCAP"):
            decode_episode(bad, tmp_path / "e.mcap")
    v2 = _rewrite(blob, tmp_path / "a.mcap", lambda t, d: d, {"format_version": "2"})
    with pytest.raises(
        ReaderError, match=r"b\.mcap: episode format version 2; .* reads 3 .*re-run `miracle ingest`"
    ):
        decode_episode(v2, tmp_path / "b.mcap")
    with pytest.raises(
        ArtifactError, match=r"c\.mcap: episode format version 2; this MIRACLE reads version 3"
    ):
        read_episode(_write(tmp_path / "c.mcap", v2))  # the strict reader, in one line


def test_reader_imports_nothing_of_the_project(tmp_path: Path) -> None:
    dataset = make_dataset(tmp_path / "dataset", {"training": 1, "test": 2})
    code = (
        "import sys, miracle_reader as m\n"
        f"ds = m.open_dataset({str(dataset)!r}); df = ds.frames(); assert len(df) > 0\n"
        "bad = sorted(k for k in sys.modules if k.split('.')[0] in "
        "{'jsonschema', 'schemas', 'stages', 'pipeline', 'torch'})\n"
        "print(bad)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=tmp_path
    )
    assert out.stdout.strip() == "[]"


def test_splits_filter_episodes(tmp_path: Path) -> None:
    dataset = make_dataset(tmp_path / "dataset", {"training": 1, "test": 2})
    ds = open_dataset(dataset)
    with pytest.raises(ReaderError, match=r"no splits\.json"):
        ds.episodes(split="test")
    episodes = ds.manifest["episodes"]
    layouts = [layout_of(miracle_reader.read_episode_meta(dataset / e["path"])) for e in episodes]
    record = splits_record(episodes, 5, layouts=layouts)
    assert record is not None
    (dataset / "splits.json").write_text(json.dumps(record))
    ds = open_dataset(dataset)
    test, fold1 = ds.episodes(split="test"), ds.episodes(split=1)
    assert {i.participant for i in test} == set(record["recommended"]["test"]) and len(test) == 2
    assert {i.participant for i in fold1} == set(record["folds"][1]["participants"])
    assert ds.episodes(split="train") == []
    with pytest.raises(ReaderError, match="choose one of"):
        ds.episodes(split="holdout")


def test_an_old_splits_file_is_still_read(tmp_path: Path) -> None:
    """Format 1 of splits.json (no grouped_by: sorted pseudonyms dealt round-robin), as older datasets
    and bundles carry it."""
    dataset = make_dataset(tmp_path / "dataset")
    test, validation = participant_folds(PARTICIPANTS, 2)
    old = {
        "format_version": 1,
        "unit": "participant",
        "method": "stages.common.io.splits.participant_folds: the sorted pseudonyms dealt round-robin",
        "k": 2,
        "folds": [
            {"fold": 0, "participants": test, "episodes": 2},
            {"fold": 1, "participants": validation, "episodes": 2},
        ],
        "recommended": {
            "rule": "fold 0 is the test set, fold 1 the validation set, the other folds the training set",
            "train": [],
            "validation": validation,
            "test": test,
            "episodes": {"train": 0, "validation": 2, "test": 2},
        },
        "blocks": "DeFINE's blocks are not a split",
    }
    schemas.validate("miracle.splits", old, "splits.json")
    (dataset / "splits.json").write_text(json.dumps(old))
    ds = open_dataset(dataset)
    assert {i.participant for i in ds.episodes(split="test")} == set(test)
    assert {i.participant for i in ds.episodes(split=1)} == set(validation)
    assert ds.split_participants("validation") == validation and ds.episodes(split="train") == []


def test_a_wrong_format_version_is_refused(tmp_path: Path) -> None:
    dataset = make_dataset(tmp_path / "dataset")
    manifest = json.loads((dataset / "manifest.json").read_text())
    (dataset / "manifest.json").write_text(json.dumps({**manifest, "format_version": 1}))
    with pytest.raises(ReaderError, match="dataset format version 1; this miracle_reader reads 3"):
        open_dataset(dataset)
    shutil.rmtree(dataset)
    with pytest.raises(ReaderError, match="no manifest"):
        open_dataset(dataset)
    assert schemas.available()  # the schemas are the project's, not the reader's


def test_an_episode_without_any_stimulus_reads_as_nan(tmp_path: Path) -> None:
    data = _data()
    blank = type(data)(**{**data.__dict__, "stimulus_xy": np.full_like(data.stimulus_xy, np.nan)})
    ep = decode_episode(encode_episode(blank), tmp_path / "e.mcap")
    assert ep.stimulus_xy.shape == (len(ep.t), 2) and np.isnan(ep.stimulus_xy).all()
    assert not ep.stimulus_reconstructed.any()


def test_fixity_alone_needs_no_pandas(tmp_path: Path) -> None:
    code = "import sys, miracle_reader.fixity; print('pandas' in sys.modules, 'numpy' in sys.modules)"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=tmp_path
    )
    assert out.stdout.split() == ["False", "False"]  # ingest workers check key folders with it


def test_every_fly_shown_reads_in_goal_order(tmp_path: Path) -> None:
    base = _data()
    other = base.stimulus_xy + np.array([-7.0, 7.0])  # a second fly, circling goal end_2 (index 1)
    meta = dict(base.meta)
    meta["goals"] = [[3.0, -4.0], [-4.0, 3.0]]
    flies = [
        {"goal_index": 0, "center": [3.0, -4.0], "rows": 45},
        {"goal_index": 1, "center": [-4.0, 3.0], "rows": 45},
    ]
    meta["stimulus"] = {**meta["stimulus"], "flies": flies}
    data = type(base)(**{**base.__dict__, "meta": meta, "flies": (*base.flies, FlyRows(1, other, 1.2))})
    blob = encode_episode(data)
    ep = decode_episode(blob, tmp_path / "e.mcap")
    strict = read_episode(_write(tmp_path / "e.mcap", blob))
    assert ep.fly_goals == strict.fly_goals == (0, 1) and len(ep.flies) == 2
    for (t, xy), want in zip(ep.flies, (base.stimulus_xy, other), strict=True):
        np.testing.assert_array_equal(t, base.t[5:])  # the rows where the fly was reconstructed
        np.testing.assert_allclose(xy, want[5:], atol=1e-6)
    np.testing.assert_array_equal(strict.flies[1][1], ep.flies[1][1])
    assert ep.room_size_xy == (10.0, 10.0) and ep.layout == "L0123456789ab"
    topics = {c.topic: c.metadata for c in read_mcap(tmp_path / "e.mcap").channels.values()}
    assert topics["/stimulus/fly_2/pose"] == {"frame_id": "room", "reconstructed": "true", "goal": "end_2"}
    with pytest.raises(ValueError, match="goal order"):
        type(base)(**{**data.__dict__, "flies": data.flies[::-1]})
    listed_once = {**meta, "stimulus": {**meta["stimulus"], "flies": flies[:1]}}
    lying = _rewrite(
        blob, tmp_path / "l.mcap", lambda t, d: d, {"stimulus": json.dumps(listed_once["stimulus"])}
    )
    with pytest.raises(ReaderError, match=r"fly channels for goals \[0, 1\], metadata lists flies \[0\]"):
        decode_episode(lying, tmp_path / "l.mcap")
