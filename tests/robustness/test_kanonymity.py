"""Quasi-identifiers (age band, gender, degree) are k-anonymous across the dataset, k configurable
(default 3): groups smaller than k are generalised (wider age bands) or suppressed, and the manifest and
the bundle's dataset card say what was done."""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stages.common.io.episode_io import read_episode, read_manifest
from stages.handoff import HandoffConfig
from stages.handoff import run as handoff
from stages.ingest.kanon import QuasiIdentifiers, k_anonymise
from tests.robustness.study import ingest, simulate_study

_QI = st.builds(
    QuasiIdentifiers,
    age=st.one_of(st.none(), st.integers(1, 129)),
    gender=st.sampled_from([None, "female", "male", "diverse", "undisclosed"]),
    degree=st.sampled_from([None, "school", "bachelor", "master"]),
)


def _groups(by_participant: dict[str, dict[str, str | None]]) -> Counter[tuple[str | None, ...]]:
    return Counter((q["age_band"], q["gender"], q["degree"]) for q in by_participant.values())


@settings(max_examples=150, deadline=None, derandomize=True)
@given(
    people=st.dictionaries(st.from_regex(r"p-[0-9a-f]{12}", fullmatch=True), _QI, max_size=40),
    k=st.integers(1, 6),
    width=st.integers(1, 25),
)
def test_k_anonymise_property(people: dict[str, QuasiIdentifiers], k: int, width: int) -> None:
    result = k_anonymise(people, k, width)
    assert set(result.by_participant) == set(people)
    for combo, size in _groups(result.by_participant).items():
        assert combo == (None, None, None) or size >= k, (combo, size)
    assert result.width_used is None or result.width_used in {width, 2 * width, 4 * width}
    for who, q in result.by_participant.items():
        raw = people[who]
        if q == {"age_band": None, "gender": None, "degree": None}:
            continue
        assert (q["gender"], q["degree"]) == (raw.gender, raw.degree)
        if raw.age is None:
            assert q["age_band"] is None
        else:
            assert q["age_band"] is not None
            low, high = (int(v) for v in q["age_band"].split("-"))
            assert low <= raw.age <= high and high - low + 1 == result.width_used
    assert result.steps
    assert (result.suppressed > 0) == any("suppressed" in s for s in result.steps)


#: Six participants: three similar women in their twenties, two men in their forties, one outlier.
DETAILS = [
    {"age": 21, "gender": "Female", "degree": "Bachelor"},
    {"age": 24, "gender": "female", "degree": "BSc"},
    {"age": 29, "gender": "F", "degree": "bachelor's"},
    {"age": 41, "gender": "Male", "degree": "Master"},
    {"age": 48, "gender": "male", "degree": "MSc"},
    {"age": 77, "gender": "non-binary", "degree": "PhD"},
]


@pytest.fixture(scope="module")
def six(tmp_path_factory: pytest.TempPathFactory) -> Path:
    base = tmp_path_factory.mktemp("kanon")
    raw, _ = simulate_study(base, participants=6, training=1, test=1, seed=3)
    for details, path in zip(DETAILS, sorted(raw.glob("*/*/S001/participant_details.json")), strict=True):
        doc = json.loads(path.read_text(encoding="utf-8"))
        doc.update(details)
        path.write_text(json.dumps(doc), encoding="utf-8")
    return raw


def _dataset_groups(dataset: Path) -> Counter[tuple[str | None, ...]]:
    per_participant = {}
    for entry in read_manifest(dataset)["episodes"]:
        meta = read_episode(dataset / entry["path"]).meta
        per_participant[meta["participant"]] = meta["quasi_identifiers"]
    return _groups(per_participant)


@pytest.mark.parametrize(("k", "expected_suppressed"), [(2, 1), (3, 3)])
def test_dataset_is_k_anonymous_and_the_card_says_so(
    k: int, expected_suppressed: int, six: Path, tmp_path: Path, note: Callable[..., None]
) -> None:
    options = {} if k == 3 else {"k": k}  # k=3 is the default
    ingest(six, tmp_path / "dataset", tmp_path / "key", **options)
    groups = _dataset_groups(tmp_path / "dataset")
    for combo, size in groups.items():
        assert combo == (None, None, None) or size >= k, (combo, size)
    anonymisation = read_manifest(tmp_path / "dataset")["anonymisation"]
    assert anonymisation["k"] == k
    assert anonymisation["suppressed_participants"] == expected_suppressed
    assert groups.get((None, None, None), 0) == expected_suppressed
    handoff(HandoffConfig(tmp_path / "dataset", tmp_path / "bundle", progress=False))
    card = (tmp_path / "bundle" / "README.md").read_text(encoding="utf-8")
    assert f"{k}-anonymity" in card
    for step in anonymisation["steps"]:
        assert step in card, step
    note(kanon_datasets_checked=1)
