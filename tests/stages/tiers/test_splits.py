"""``splits.json``: training's layout-group folds (repeat 0) and the recommended split, in the dataset."""

from __future__ import annotations

import hmac
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest

import schemas
from schemas.errors import ConfigError, SchemaError
from stages.common.io.episode_io import read_manifest
from stages.common.io.hashing import sha256_file
from stages.common.io.splits import DEFAULT_FOLD_SEED, participant_folds
from stages.common.io.splits_file import splits_record
from stages.tiers import TiersConfig, run
from stages.train.config import TrainConfig
from stages.train.cv import plan_folds
from tests.stages.handoff.tiny_dataset import PARTICIPANTS, make_dataset

# 12 people, 3 episodes each: 4 share one layout (DeFINE's fixed scenario1), 8 have their own.
PEOPLE = [f"p-{i:012x}" for i in range(12)]
LAYOUT = {p: "Lshared" if i < 4 else f"L{i:012x}" for i, p in enumerate(PEOPLE)}


def _episodes(people: list[str], per_person: int = 3) -> list[dict[str, object]]:
    return [{"participant": p} for p in people for _ in range(per_person)]


def _record(people: list[str], layout: Mapping[str, str | None], folds: int = 5) -> dict[str, Any]:
    episodes = _episodes(people)
    record = splits_record(episodes, folds, layouts=[layout[str(e["participant"])] for e in episodes])
    assert record is not None
    schemas.validate("miracle.splits", record, "splits.json")
    return record


def test_folds_are_the_training_folds_and_hold_every_participant_once() -> None:
    record = _record(PEOPLE, LAYOUT)
    folds = [f["participants"] for f in record["folds"]]
    layouts = {p: [LAYOUT[p]] * 3 for p in PEOPLE}
    # the very folds training cross-validates over: repeat 0, training's default fold seed
    assert TrainConfig(Path("d"), Path("o")).fold_seed == DEFAULT_FOLD_SEED == record["fold_seed"]
    training = plan_folds(PEOPLE, 5, layouts=layouts, repeat=0, seed=DEFAULT_FOLD_SEED)
    assert folds == [list(f.test) for f in training]
    assert record["recommended"]["validation"] == list(training[0].validation)
    assert record["grouped_by"] == "layout" and record["format_version"] == 2
    assert record["layouts"] == 9 and record["participants_without_layout"] == 0
    assert sorted(p for f in folds for p in f) == PEOPLE
    assert [f["episodes"] for f in record["folds"]] == [3 * len(f) for f in folds]
    assert sum(record["recommended"]["episodes"].values()) == 36
    assert "not a split" in record["blocks"]


def test_the_recommended_split_holds_layouts_out() -> None:
    rec = _record(PEOPLE, LAYOUT)["recommended"]
    assert sorted(rec["train"] + rec["validation"] + rec["test"]) == PEOPLE
    test_layouts = {LAYOUT[p] for p in rec["test"]}
    assert not test_layouts & {LAYOUT[p] for p in rec["train"] + rec["validation"]}
    assert not {LAYOUT[p] for p in rec["validation"]} & {LAYOUT[p] for p in rec["train"]}
    sharing = [f["participants"] for f in _record(PEOPLE, LAYOUT)["folds"] if PEOPLE[0] in f["participants"]]
    assert set(PEOPLE[:4]) <= set(sharing[0])  # scenario1's four people stay together
    # the round-robin of format 1 would have split them between test and training
    old = participant_folds(PEOPLE, 5)
    assert {LAYOUT[p] for p in old[0]} & {LAYOUT[p] for f in old[2:] for p in f}


def test_another_key_gives_the_same_folds_renamed() -> None:
    """Every pseudonym renamed (another key): other names in another sorted order, the same people."""
    rename = {p: "p-" + hmac.new(b"another key", p.encode(), "sha256").hexdigest()[:12] for p in PEOPLE}
    assert sorted(rename.values()) != [rename[p] for p in PEOPLE]  # the key changed the order
    mine = _record(PEOPLE, LAYOUT)
    theirs = _record([rename[p] for p in PEOPLE], {rename[p]: lay for p, lay in LAYOUT.items()})
    assert [sorted(rename[p] for p in f["participants"]) for f in mine["folds"]] == [
        f["participants"] for f in theirs["folds"]
    ]
    for part in ("train", "validation", "test"):
        assert sorted(rename[p] for p in mine["recommended"][part]) == theirs["recommended"][part]


def test_one_layout_for_everyone_falls_back_to_participants_and_says_so() -> None:
    record = _record(PEOPLE, dict.fromkeys(PEOPLE, "Lscenario1"))
    assert record["grouped_by"] == "participant" and "pseudonym key decides" in record["method"]
    assert sorted(len(f["participants"]) for f in record["folds"]) == [2, 2, 2, 3, 3]
    unknown = _record(PEOPLE, dict.fromkeys(PEOPLE))  # no layout recorded at all
    assert unknown["grouped_by"] == "participant" and unknown["participants_without_layout"] == 12


def test_fewer_participants_than_folds_one_participant_and_bad_layouts() -> None:
    record = _record(PEOPLE[:3], LAYOUT)
    assert record["k"] == 3 and all(len(f["participants"]) == 1 for f in record["folds"])
    assert splits_record(_episodes(PEOPLE[:1]), 5, layouts=[None] * 3) is None  # nobody to hold out
    with pytest.raises(ConfigError, match="2 layouts for 3 episodes"):
        splits_record(_episodes(PEOPLE[:1]), 5, layouts=[None] * 2)


def test_the_schema_takes_format_1_and_wants_the_new_fields_in_format_2() -> None:
    record = _record(PEOPLE, LAYOUT)
    old = {k: v for k, v in record.items() if k not in ("grouped_by", "fold_seed", "layouts")}
    old = {k: v for k, v in old.items() if k != "participants_without_layout"} | {"format_version": 1}
    schemas.validate("miracle.splits", old, "splits.json")  # what older datasets carry
    with pytest.raises(SchemaError):
        schemas.validate("miracle.splits", old | {"format_version": 2}, "splits.json")


def test_tiers_write_splits_into_the_dataset_and_the_manifest(tmp_path: Path) -> None:
    ds = make_dataset(tmp_path / "dataset")
    result = run(TiersConfig(ds, workers=1, progress=False))
    assert result.splits == ds / "splits.json"
    first = (ds / "splits.json").read_bytes()
    record = json.loads(first)
    schemas.validate("miracle.splits", record, "splits.json")
    assert record["k"] == len(PARTICIPANTS) and record["recommended"]["test"] == [sorted(PARTICIPANTS)[0]]
    # the tiny dataset's two people share its one layout: single participants, and the file says so
    assert record["grouped_by"] == "participant" and record["layouts"] == 1
    reports = {r["path"]: r["sha256"] for r in read_manifest(ds)["reports"]}
    assert reports["splits.json"] == sha256_file(ds / "splits.json")
    run(TiersConfig(ds, workers=1, progress=False))
    assert (ds / "splits.json").read_bytes() == first  # a rerun writes the same bytes, listed once
    assert [r["path"] for r in read_manifest(ds)["reports"]].count("splits.json") == 1
