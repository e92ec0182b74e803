"""The whole ingest stage on sessions the tests write: formats, bad input, accounting, reruns, the output."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from schemas.errors import LockError
from stages.common.io.episode_io import read_episode, read_manifest
from stages.common.io.lock import output_lock
from stages.ingest import IngestConfig, run
from stages.ingest.anonymise import pseudonym
from stages.ingest.errors import IngestConfigError, NothingIngestedError, RawFolderError
from stages.verify import verify_dataset
from tests.stages.ingest.dataset_text import read_dataset_text
from tests.stages.ingest.define_files import HEADER4, SessionSpec, movement_rows, write_session

KEY = "0123456789abcdef" * 4


def _key(tmp_path: Path) -> Path:
    path = tmp_path / "secret.key"
    path.write_text(KEY + "\n")
    return path


def _run(raw: Path, out: Path, key: Path, **options: object) -> object:
    return run(IngestConfig(raw=raw, out=out, key=key, progress=False, **options))  # type: ignore[arg-type]


def _tree(folder: Path) -> dict[str, str]:
    return {
        p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _who(ppid: str) -> str:
    return pseudonym(KEY.encode(), ppid)


@pytest.fixture
def study(tmp_path: Path) -> Path:
    """Several experiment folders, both DeFINE builds, and one session per bad-input class."""
    raw = tmp_path / "raw"
    junk = (
        HEADER4
        + "\n"
        + "\n".join(movement_rows(1.0, (3.0, -4.0)))
        + "\n\xde\xad,\x00\x01\n1.9,\xfe\xff,2,3\n"
    )
    write_session(SessionSpec(raw, ppid="P_old"))  # older build: 4 columns, old keys, no scoring_method
    write_session(
        SessionSpec(
            raw,
            experiment="scenario2_controller",
            ppid="P_new",
            six_columns=True,
            scoring_method="Method 2",
            new_keys=True,
            movement={
                1: b"",  # empty file
                2: b"\xef\xbb\xbf" + junk.replace("\n", "\r\n").encode("latin-1"),  # BOM, CRLF, junk bytes
            },
        )
    )
    write_session(SessionSpec(raw, ppid="P_bad", marked_bad=True))
    write_session(SessionSpec(raw, ppid="P_aborted", with_results=False, details=None))
    write_session(SessionSpec(raw, ppid="P_nosettings", skip_files=("scenarioSettings.json",)))
    odd = raw / "loose"
    odd.mkdir()
    (odd / "player_movement_T001.csv").write_text(HEADER4 + "\n1,0,0,0\n2,0,0,0\n")
    return raw


def test_every_movement_file_is_an_episode_or_rejected_with_a_reason(study: Path, tmp_path: Path) -> None:
    before = _tree(study)
    result = _run(study, tmp_path / "ds", _key(tmp_path))
    manifest = read_manifest(tmp_path / "ds")
    assert manifest["counts"]["movement_files"] == 21
    assert len(manifest["episodes"]) + len(manifest["rejected"]) == 21
    reasons = {r["source"]: r["reason"] for r in manifest["rejected"]}
    new, bad, nosettings = _who("P_new"), _who("P_bad"), _who("P_nosettings")
    assert reasons[f"{new} S001 T001"] == "empty movement file"
    assert all(reasons[f"{bad} S001 T00{t}"] == "session marked as bad in notes.json" for t in range(1, 5))
    assert reasons[f"{nosettings} S001 T001"].startswith("scenarioSettings.json missing")
    assert reasons[f"{_who('loose')} T001"] == "folder is not <experiment>/<ppid>/S<nnn>"
    assert result.episodes == 11  # type: ignore[attr-defined]
    assert _tree(study) == before  # the raw folder is never modified


def test_old_and_release_builds_and_repaired_files(study: Path, tmp_path: Path) -> None:
    _run(study, tmp_path / "ds", _key(tmp_path))
    episodes = tmp_path / "ds" / "episodes"
    old = read_episode(episodes / f"{_who('P_old')}_S001_T003.mcap").meta
    assert (old["source_format"], old["scoring_method"], old["block_name"], old["trial_in_block"]) == (
        "define-4col",
        None,
        "test",
        1,
    )
    assert old["goal_resolution"] == "distance_match" and old["active_goal"] == [-4.0, 3.0]
    assert old["scenario"] == "scenario1" and old["locomotion"] == "keyboard"
    release = read_episode(episodes / f"{_who('P_new')}_S001_T003.mcap").meta
    assert release["source_format"] == "define-6col" and release["scoring_method"] == "Method 2"
    assert release["source_columns"][-2:] == ["Sound On", "Lights On"]
    junky = read_episode(episodes / f"{_who('P_new')}_S001_T002.mcap").meta  # each file by its own header
    assert junky["source_format"] == "define-4col"
    assert junky["rows"] == {
        "source": 42,
        "kept": 40,
        "dropped": {"unparsable": 1, "wrong_field_count": 1},
        "repaired": {},
    }
    assert junky["scenario"] == "scenario2" and junky["locomotion"] == "keyboard"


def test_aborted_session_is_kept_with_blocks_from_the_settings(study: Path, tmp_path: Path) -> None:
    _run(study, tmp_path / "ds", _key(tmp_path))
    metas = [
        read_episode(p).meta for p in sorted((tmp_path / "ds" / "episodes").glob(f"{_who('P_aborted')}*"))
    ]
    assert [(m["block"], m["trial_in_block"], m["block_name"]) for m in metas] == [
        (1, 1, "training"),
        (1, 2, "training"),
        (2, 1, "test"),
        (2, 2, "test"),
    ]
    assert all(not m["session_complete"] and m["score"] is None and m["distance"] is None for m in metas)
    assert [m["goal_resolution"] for m in metas] == ["unresolved"] * 4
    assert all(m["stimulus"]["rows"] == 0 and m["quasi_identifiers"]["age_band"] is None for m in metas)
    assert all(
        read_episode(p).stimulus_xy.size
        and (read_episode(p).stimulus_xy != read_episode(p).stimulus_xy).all()
        for p in (tmp_path / "ds" / "episodes").glob(f"{_who('P_aborted')}*")
    )


def test_no_personal_data_and_verify_passes(study: Path, tmp_path: Path) -> None:
    _run(study, tmp_path / "ds", _key(tmp_path))
    text = read_dataset_text(tmp_path / "ds").everything()
    for marker in (
        "P_old",
        "P_new",
        "P_aborted",
        "Onur",
        "onur@example.org",
        "07/06/2019",
        "C:\\",
        KEY,
        "Bachelor",
        "Female",
        "loose",
        "scenario2_controller",
    ):
        assert marker not in text, marker
    assert verify_dataset(tmp_path / "ds").findings == ()


def test_rerun_is_byte_identical_and_sweeps_leftovers(study: Path, tmp_path: Path) -> None:
    out, key = tmp_path / "ds", _key(tmp_path)
    _run(study, out, key)
    first = _tree(out)
    (out / "episodes" / ".tmp-crashed").write_bytes(b"half")
    (out / "episodes" / f"{_who('P_gone')}_S001_T001.mcap").write_bytes(b"from an earlier run")
    result = _run(study, out, key)
    assert _tree(out) == first
    assert result.stale_removed == 2  # type: ignore[attr-defined]


@pytest.mark.slow
def test_two_workers_give_the_same_bytes(study: Path, tmp_path: Path) -> None:
    key = _key(tmp_path)
    _run(study, tmp_path / "one", key)
    _run(study, tmp_path / "two", key, workers=2)
    assert _tree(tmp_path / "one") == _tree(tmp_path / "two")


def test_ground_truth_is_joined_in_the_room_frame(tmp_path: Path) -> None:
    raw = tmp_path / "raw"
    write_session(SessionSpec(raw, ppid="P_sim", trials=((1, 0), (2, 1))))
    truth = tmp_path / "truth.json"
    truth.write_text(
        json.dumps(
            {
                "format": "miracle.ground_truth/1",
                "trials": [
                    {
                        "experiment": "scenario1_keyboard",
                        "ppid": "P_sim",
                        "session": 1,
                        "trial": 2,
                        "goal": [-4, 3],
                    }
                ],
            }
        )
    )
    _run(raw, tmp_path / "ds", _key(tmp_path), truth=truth)
    episodes = sorted((tmp_path / "ds" / "episodes").glob("*.mcap"))
    assert [read_episode(p).meta["true_goal"] for p in episodes] == [None, [-4.0, 3.0]]
    assert read_manifest(tmp_path / "ds")["ground_truth"] is True
    assert [read_episode(p).meta["true_strategy"] for p in episodes] == [None, None]  # version 1: no strategy
    trial = {"experiment": "scenario1_keyboard", "ppid": "P_sim", "session": 1, "trial": 2, "goal": [-4, 3]}
    strategy = {**trial, "strategy": "near", "strategy_point": [-3.5, 2.25]}
    truth.write_text(json.dumps({"format": "miracle.ground_truth/2", "trials": [strategy]}))
    _run(raw, tmp_path / "ds3", _key(tmp_path), truth=truth)
    meta = read_episode(sorted((tmp_path / "ds3" / "episodes").glob("*.mcap"))[1]).meta
    assert (meta["true_goal"], meta["true_strategy"], meta["true_strategy_point"]) == (
        [-4.0, 3.0],
        "near",
        [-3.5, 2.25],
    )
    for bad in (
        {**strategy, "strategy": "Near!"},
        {**strategy, "strategy_point": [1.0, float("nan")]},
        trial,
    ):
        truth.write_text(json.dumps({"format": "miracle.ground_truth/2", "trials": [bad]}))
        with pytest.raises(RawFolderError, match=r"trial entry 0 lacks .* strategy, strategy_point"):
            _run(raw, tmp_path / "ds4", _key(tmp_path), truth=truth)
    truth.write_text("{}")
    with pytest.raises(RawFolderError, match="--truth"):
        _run(raw, tmp_path / "ds2", _key(tmp_path), truth=truth)


def test_nothing_ingestible_is_an_error_with_the_reason(tmp_path: Path) -> None:
    raw = tmp_path / "raw"
    write_session(SessionSpec(raw, marked_bad=True))
    with pytest.raises(NothingIngestedError, match="session marked as bad"):
        _run(raw, tmp_path / "ds", _key(tmp_path))
    (tmp_path / "empty").mkdir()
    with pytest.raises(RawFolderError, match="holds no DeFINE session"):
        _run(tmp_path / "empty", tmp_path / "ds", _key(tmp_path))


def test_output_inside_raw_and_a_held_lock_are_refused(tmp_path: Path) -> None:
    raw = tmp_path / "raw"
    write_session(SessionSpec(raw, trials=((1, 0), (2, 1))))
    with pytest.raises(IngestConfigError, match="overlap"):
        IngestConfig(raw=raw, out=raw / "ds", key=_key(tmp_path))
    with output_lock(tmp_path / "ds"), pytest.raises(LockError, match="another run"):
        _run(raw, tmp_path / "ds", _key(tmp_path))


def test_symlinks_out_of_the_raw_folder_are_not_read(tmp_path: Path) -> None:
    raw = tmp_path / "raw"
    folder = write_session(SessionSpec(raw, trials=((1, 0), (2, 1))))
    outside = tmp_path / "outside.csv"
    outside.write_bytes((folder / "player_movement_T002.csv").read_bytes())
    (folder / "player_movement_T002.csv").unlink()
    (folder / "player_movement_T002.csv").symlink_to(outside)
    (raw / "elsewhere").symlink_to(tmp_path, target_is_directory=True)  # never walked into
    _run(raw, tmp_path / "ds", _key(tmp_path))
    manifest = read_manifest(tmp_path / "ds")
    assert manifest["counts"]["movement_files"] == 2 and len(manifest["episodes"]) == 1
    assert (
        manifest["rejected"][0]["reason"]
        == "movement file symlink pointing outside the raw folder (not read)"
    )


def test_k_anonymity_counts_only_participants_that_kept_an_episode(tmp_path: Path) -> None:
    raw = tmp_path / "raw"
    details = {"age": 34, "gender": "male", "degree": "Master"}
    for ppid in ("P_a", "P_b", "P_c"):
        write_session(
            SessionSpec(raw, ppid=ppid, trials=((1, 0), (2, 1)), details=details, marked_bad=ppid == "P_c")
        )
    _run(raw, tmp_path / "ds", _key(tmp_path))
    manifest = read_manifest(tmp_path / "ds")
    assert manifest["counts"]["participants"] == 2
    assert manifest["anonymisation"]["suppressed_participants"] == 2  # a group of 3 before P_c was dropped
    for entry in manifest["episodes"]:
        qi = read_episode(tmp_path / "ds" / entry["path"]).meta["quasi_identifiers"]
        assert qi == {"age_band": None, "gender": None, "degree": None}
    _run(raw, tmp_path / "k2", _key(tmp_path), k=2)
    qi = read_episode(tmp_path / "k2" / read_manifest(tmp_path / "k2")["episodes"][0]["path"]).meta
    assert qi["quasi_identifiers"] == {"age_band": "30-39", "gender": "male", "degree": "master"}


def test_two_files_of_one_trial_give_one_episode(tmp_path: Path) -> None:
    raw = tmp_path / "raw"
    folder = write_session(SessionSpec(raw, trials=((1, 0), (2, 1))))
    (folder / "player_movement_T1.csv").write_bytes((folder / "player_movement_T001.csv").read_bytes())
    _run(raw, tmp_path / "ds", _key(tmp_path))
    manifest = read_manifest(tmp_path / "ds")
    assert len(manifest["episodes"]) == 2
    assert [r["reason"] for r in manifest["rejected"]] == ["another movement file has the same trial number"]
