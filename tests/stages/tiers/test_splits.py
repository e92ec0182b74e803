"""``splits.json``: participant folds (the ones training uses) and the recommended split, in the dataset."""

from __future__ import annotations

import json
from pathlib import Path

import schemas
from stages.common.io.episode_io import read_manifest
from stages.common.io.hashing import sha256_file
from stages.common.io.splits import participant_folds
from stages.common.io.splits_file import splits_record
from stages.tiers import TiersConfig, run
from tests.stages.handoff.tiny_dataset import PARTICIPANTS, make_dataset


def _episodes(people: int, per_person: int = 3) -> list[dict[str, object]]:
    return [{"participant": f"p-{i:012x}"} for i in range(people) for _ in range(per_person)]


def test_folds_hold_every_participant_once_and_are_the_training_folds() -> None:
    episodes = _episodes(12)
    record = splits_record(episodes, folds=5)
    assert record is not None
    schemas.validate("miracle.splits", record, "splits.json")
    folds = [f["participants"] for f in record["folds"]]
    people = sorted({str(e["participant"]) for e in episodes})
    assert folds == participant_folds(people, 5)  # the very folds training cross-validates over
    assert sorted(p for f in folds for p in f) == people
    assert max(map(len, folds)) - min(map(len, folds)) <= 1
    assert [f["episodes"] for f in record["folds"]] == [3 * len(f) for f in folds]
    rec = record["recommended"]
    assert rec["test"] == folds[0] and rec["validation"] == folds[1]
    assert sorted(rec["train"] + rec["validation"] + rec["test"]) == people
    assert not set(rec["train"]) & set(rec["test"]) and not set(rec["train"]) & set(rec["validation"])
    assert sum(rec["episodes"].values()) == len(episodes)
    assert "not a split" in record["blocks"]


def test_fewer_participants_than_folds_and_one_participant() -> None:
    record = splits_record(_episodes(3), folds=5)
    assert (
        record is not None and record["k"] == 3 and all(len(f["participants"]) == 1 for f in record["folds"])
    )
    assert splits_record(_episodes(1), folds=5) is None  # nobody to hold out: no file, not an empty one


def test_tiers_write_splits_into_the_dataset_and_the_manifest(tmp_path: Path) -> None:
    ds = make_dataset(tmp_path / "dataset")
    result = run(TiersConfig(ds, workers=1, progress=False))
    assert result.splits == ds / "splits.json"
    first = (ds / "splits.json").read_bytes()
    record = json.loads(first)
    schemas.validate("miracle.splits", record, "splits.json")
    assert record["k"] == len(PARTICIPANTS) and record["recommended"]["test"] == [sorted(PARTICIPANTS)[0]]
    reports = {r["path"]: r["sha256"] for r in read_manifest(ds)["reports"]}
    assert reports["splits.json"] == sha256_file(ds / "splits.json")
    run(TiersConfig(ds, workers=1, progress=False))
    assert (ds / "splits.json").read_bytes() == first  # a rerun writes the same bytes, listed once
    assert [r["path"] for r in read_manifest(ds)["reports"]].count("splits.json") == 1
