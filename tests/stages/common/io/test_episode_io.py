"""The episode format's writer and reader: round trips, determinism, and refusal of damaged files."""

from __future__ import annotations

import io
import json
import math
from pathlib import Path

import numpy as np
import pytest
from mcap.writer import CompressionType, Writer

import schemas
from schemas.errors import ArtifactError, InputError, SchemaError
from stages.common.io.episode_io import (
    CHANNELS,
    FORMAT_VERSION,
    EpisodeData,
    FlyRows,
    encode_episode,
    read_episode,
    read_manifest,
    write_episode,
    write_manifest,
)
from stages.common.io.episode_messages import (
    encode_pose,
    encode_raw_row,
    encode_raw_rows,
    yaw_from_quaternion,
)

N = 50


def _meta(**changes: object) -> dict[str, object]:
    meta: dict[str, object] = {
        "format_version": FORMAT_VERSION,
        "episode_id": "p-0123456789ab_S001_T002",
        "participant": "p-0123456789ab",
        "session": 1,
        "trial": 2,
        "trial_in_block": 2,
        "block": 1,
        "block_name": "training",
        "session_complete": True,
        "scenario": "scenario1",
        "locomotion": "keyboard",
        "scoring_method": None,
        "score": 1.5,
        "distance": 0.2,
        "path_length": 7.0,
        "path_length_computed": 7.1,
        "duration_s": 0.98,
        "trial_time_limit_s": 120.0,
        "room_size": [10.0, 4.0, 10.0],
        "walls_present": True,
        "goals": [[3.0, -4.0]],
        "start": [-4.5, -4.5, 0.78],
        "active_goal": [3.0, -4.0],
        "active_goal_index": 0,
        "goal_resolution": "single_goal",
        "goal_resolution_error_m": None,
        "true_goal": None,
        "true_strategy": None,
        "true_strategy_point": None,
        "layout": "L0123456789ab",
        "stimulus": {
            "reconstructed": True,
            "radius": 0.75,
            "speed": 1.0,
            "height": 1.0,
            "center": [3.0, -4.0],
            "rows": N - 5,
            "offset": 0.5,
            "offset_step": 0.005,
            "height_range": [0.75, 1.25],
            "flies_shown": "all_goals",
            "flies": [{"goal_index": 0, "center": [3.0, -4.0], "rows": N - 5}],
        },
        "rows": {"source": N + 1, "kept": N, "dropped": {"blank": 1}, "repaired": {}},
        "source_format": "define-4col",
        "source_columns": ["time", "pos_x", "pos_z", "rot_y"],
        "quasi_identifiers": {"age_band": "30-39", "gender": None, "degree": None},
    }
    meta.update(changes)
    return meta


def _data(**changes: object) -> EpisodeData:
    t = np.round(np.arange(N) * 0.02, 6)
    stimulus = np.column_stack((3 + 0.75 * np.cos(t), -4 + 0.75 * np.sin(t)))
    stimulus[:5] = np.nan
    fields: dict[str, object] = {
        "meta": _meta(),
        "t": t,
        "xy": np.column_stack((np.linspace(-4.5, 2.0, N), np.linspace(-4.5, -3.0, N))),
        "yaw": np.linspace(-3.0, 3.0, N),
        "stimulus_xy": stimulus,
        "stimulus_z": 1.0,
        "raw_columns": ("time", "pos_x", "pos_z", "rot_y"),
        "raw_texts": tuple((f"{v:.6f}".rstrip("0").rstrip("."), "1.5", "-2", "45") for v in t),
        "row_index": np.arange(N) + 1,
        "repaired": ((),) * (N - 1) + (("whitespace_trimmed",),),
        "scene": {"deletions": [], "entities": []},
        "flies": (FlyRows(0, stimulus, 1.0),),
    }
    fields.update(changes)
    return EpisodeData(**fields)  # type: ignore[arg-type]


def test_round_trip(tmp_path: Path) -> None:
    data = _data()
    write_episode(tmp_path / "e.mcap", data)
    ep = read_episode(tmp_path / "e.mcap")
    assert ep.meta == data.meta
    assert np.array_equal(ep.t, data.t) and np.allclose(ep.xy, data.xy) and np.allclose(ep.yaw, data.yaw)
    assert np.isnan(ep.stimulus_xy[:5]).all() and np.allclose(ep.stimulus_xy[5:], data.stimulus_xy[5:])


def test_bytes_are_deterministic_and_hold_every_channel(tmp_path: Path) -> None:
    blob = encode_episode(_data())
    assert blob == encode_episode(_data())
    assert f"miracle-episode/{FORMAT_VERSION}".encode() in blob[:64]
    sha = write_episode(tmp_path / "e.mcap", _data())
    assert len(sha) == 64 and (tmp_path / "e.mcap").read_bytes() == blob
    assert [c[0] for c in CHANNELS] == [
        "/tf",
        "/scene",
        "/participant/pose",
        "/participant/raw",
        "/stimulus/pose",
        "/episode",
    ]


def test_templates_equal_json_dumps() -> None:
    pose = json.loads(encode_pose(1_500_000_000, "room", (1.25, -2.0, 0.0), 0.5))
    assert (
        encode_pose(1_500_000_000, "room", (1.25, -2.0, 0.0), 0.5)
        == json.dumps(pose, separators=(",", ":")).encode()
    )
    assert yaw_from_quaternion(pose["pose"]["orientation"]) == pytest.approx(0.5)
    cols = ("time", "pos_x", "pos_z", "rot_y", "Sound On")
    row = ("0.01", "-1.5", "2", "45", "True")
    safe = encode_raw_rows([10], [3], cols, [row], [("whitespace_trimmed",)])
    assert safe == [encode_raw_row(10, 3, dict(zip(cols, row, strict=True)), ["whitespace_trimmed"])]
    tricky = encode_raw_rows([10], [3], cols, [(*row[:4], 'a"%s\\é')], [()])
    assert json.loads(tricky[0])["fields"]["Sound On"] == 'a"%s\\é'
    for message in (*safe, *tricky):
        schemas.validate("miracle.RawRow", json.loads(message), "test")
    with pytest.raises(ValueError, match="non-finite"):
        encode_pose(0, "room", (math.nan, 0.0, 0.0), 0.0)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"yaw": np.zeros(N - 1)}, "yaw has shape"),
        ({"t": np.arange(N) * 0.02 + 1}, "must start at 0"),
        ({"xy": np.full((N, 2), np.nan)}, "NaN or inf"),
    ],
)
def test_episode_data_checks_itself(changes: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        _data(**changes)


def test_invalid_metadata_is_refused_when_writing() -> None:
    with pytest.raises(SchemaError, match=r"miracle\.episode"):
        encode_episode(_data(meta=_meta(block_name="practice")))


def test_flipped_byte_and_truncation_are_refused(tmp_path: Path) -> None:
    blob = encode_episode(_data())
    for where in range(8, len(blob) - 8, max(1, len(blob) // 97)):  # header, chunks, indexes, summary
        bad = bytearray(blob)
        bad[where] ^= 0x01
        (tmp_path / "bad.mcap").write_bytes(bytes(bad))
        with pytest.raises((ArtifactError, SchemaError)):
            read_episode(tmp_path / "bad.mcap")
    (tmp_path / "short.mcap").write_bytes(blob[: len(blob) // 2])
    with pytest.raises(ArtifactError, match="not a readable MCAP"):
        read_episode(tmp_path / "short.mcap")
    with pytest.raises(ArtifactError, match="missing"):
        read_episode(tmp_path / "absent.mcap")


def _foreign(tmp_path: Path, schema_data: bytes, meta: dict[str, str]) -> Path:
    buf = io.BytesIO()
    writer = Writer(buf, compression=CompressionType.ZSTD)
    writer.start()
    sid = writer.register_schema("foxglove.PoseInFrame", "jsonschema", schema_data)
    cid = writer.register_channel("/participant/pose", "json", sid)
    writer.add_message(cid, 0, b'{"timestamp":{"sec":0,"nsec":0},"frame_id":"room","pose":{}}', 0)
    writer.add_metadata("episode", meta)
    writer.finish()
    path = tmp_path / "foreign.mcap"
    path.write_bytes(buf.getvalue())
    return path


def test_other_schema_bytes_and_invalid_messages_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ArtifactError, match="differs from this version"):
        read_episode(_foreign(tmp_path, b"{}", {}))
    real = schemas.schema_bytes("foxglove.PoseInFrame")
    with pytest.raises(SchemaError, match=r"foxglove\.PoseInFrame"):
        read_episode(_foreign(tmp_path, real, {}))


def test_manifest_round_trip_and_validation(tmp_path: Path) -> None:
    manifest = {
        "format_version": FORMAT_VERSION,
        "tool_version": "0.1.0",
        "ground_truth": False,
        "anonymisation": {
            "method": "HMAC-SHA256",
            "pseudonym_hex_chars": 12,
            "age_band_years": 10,
            "age_band_years_used": 10,
            "k": 3,
            "quasi_identifiers": ["age_band"],
            "suppressed_participants": 0,
            "steps": [],
            "free_text": "dropped",
        },
        "counts": {
            "sessions": 1,
            "participants": 1,
            "movement_files": 1,
            "episodes": 0,
            "rejected": 1,
            "source_rows": 0,
            "kept_rows": 0,
        },
        "episodes": [],
        "rejected": [{"source": "p-0123456789ab S001 T001", "reason": "empty movement file"}],
        "reports": [],
    }
    write_manifest(tmp_path, manifest)
    assert read_manifest(tmp_path) == manifest
    assert (tmp_path / "manifest.json").read_text().endswith("}\n")
    with pytest.raises(SchemaError, match=r"miracle\.manifest"):
        write_manifest(tmp_path, {**manifest, "rejected": [{"source": "C:\\Users\\x", "reason": "r"}]})
    with pytest.raises(ArtifactError, match="no manifest"):
        read_manifest(tmp_path / "nothing")
    (tmp_path / "manifest.json").write_text("{")
    with pytest.raises(ArtifactError, match="unreadable manifest"):
        read_manifest(tmp_path)
    with pytest.raises(InputError, match="does not exist"):
        write_manifest(tmp_path / "missing", manifest)


def test_a_dataset_of_another_format_version_is_refused_in_one_line(tmp_path: Path) -> None:
    (tmp_path / "manifest.json").write_text(json.dumps({"format_version": 2, "episodes": []}))
    with pytest.raises(ArtifactError, match=r"dataset format version 2; this MIRACLE reads version 3"):
        read_manifest(tmp_path)
