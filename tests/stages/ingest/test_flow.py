"""Ingest's flow: pseudonyms computed once in the parent (the key never reaches a worker), k-anonymity
decided in a first pass before any episode is written (each file written once), progress by completions."""

from __future__ import annotations

import importlib
import pickle
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any, ClassVar

import pytest

from stages.common.io.episode_io import read_episode, read_manifest
from stages.ingest import IngestConfig, run, worker
from stages.ingest.anonymise import pseudonym
from stages.ingest.session import SessionJob
from tests.stages.ingest.define_files import SessionSpec, write_session

run_module = importlib.import_module("stages.ingest.run")  # the module (the package exports run())
KEY = "fedcba9876543210" * 4
PPIDS = ("P_190607133219", "P_190607140001", "P_190607150002", "P_190607160003")
DETAILS = {"age": 32, "gender": "Female", "degree": "Bachelor's"}


@pytest.fixture
def study(tmp_path: Path) -> tuple[Path, Path]:
    """Four participants with the same details; every movement file of the last one is unusable, so only
    three keep an episode: with k=4 their group is too small once the fourth is gone."""
    raw = tmp_path / "raw"
    for n, ppid in enumerate(PPIDS):
        junk = dict.fromkeys(range(1, 5), b"not,a,movement,file\n") if n == len(PPIDS) - 1 else {}
        write_session(SessionSpec(raw, ppid=ppid, details={"ppid": ppid, **DETAILS}, movement=junk))
    key = tmp_path / "secret.key"
    key.write_text(KEY + "\n")
    return raw, key


def _config(study: tuple[Path, Path], out: Path, **options: Any) -> IngestConfig:
    raw, key = study
    return IngestConfig(raw=raw, out=out, key=key, **{"k": 4, "progress": False, **options})


def test_decided_before_writing_each_episode_written_once(
    study: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    writes: Counter[str] = Counter()
    real = worker.write_episode_file

    def counting(out: Path, episode_id: str, blob: bytes, sha256: str) -> None:
        writes[episode_id] += 1
        real(out, episode_id, blob, sha256)

    monkeypatch.setattr(worker, "write_episode_file", counting)
    result = run(_config(study, tmp_path / "ds"))
    manifest = read_manifest(tmp_path / "ds")
    assert result.episodes == 12 and result.participants == 3
    assert sorted(writes) == sorted(Path(e["path"]).stem for e in manifest["episodes"])
    assert set(writes.values()) == {1}
    # the three that kept episodes form a group smaller than k=4: suppressed, in every episode too
    assert manifest["anonymisation"]["suppressed_participants"] == 3
    for entry in manifest["episodes"]:
        meta = read_episode(tmp_path / "ds" / entry["path"]).meta
        assert meta["quasi_identifiers"] == {"age_band": None, "gender": None, "degree": None}


def test_k_decides_on_the_participants_that_keep_episodes(study: tuple[Path, Path], tmp_path: Path) -> None:
    """With k=3 the same three keep their (common) quasi-identifiers."""
    run(_config(study, tmp_path / "ds", k=3))
    manifest = read_manifest(tmp_path / "ds")
    assert manifest["anonymisation"]["suppressed_participants"] == 0
    meta = read_episode(tmp_path / "ds" / manifest["episodes"][0]["path"]).meta
    assert meta["quasi_identifiers"] == {"age_band": "30-39", "gender": "female", "degree": "bachelor"}


def test_the_key_never_reaches_a_job_and_each_pseudonym_is_computed_once(
    study: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    calls: Counter[str] = Counter()
    jobs: list[SessionJob] = []
    real_pseudonym, real_map = run_module.pseudonym, run_module.map_ordered

    def counting(key: bytes, ppid: str) -> str:
        calls[ppid] += 1
        return real_pseudonym(key, ppid)

    def capture(fn: Callable[[SessionJob], Any], items: list[SessionJob], *args: Any, **kw: Any) -> Any:
        jobs.extend(items)
        return real_map(fn, items, *args, **kw)

    monkeypatch.setattr(run_module, "pseudonym", counting)
    monkeypatch.setattr(run_module, "map_ordered", capture)
    run(_config(study, tmp_path / "ds"))
    assert calls == Counter(dict.fromkeys(PPIDS, 1))
    assert [j.participant for j in jobs] == [pseudonym(KEY.encode(), p) for p in PPIDS]
    for job in jobs:
        assert KEY.encode() not in pickle.dumps(job)


class _Bar:
    """Records a tqdm bar's total and updates."""

    seen: ClassVar[list[_Bar]] = []

    def __init__(self, total: int, **_kw: Any) -> None:
        self.total, self.n = total, 0
        _Bar.seen.append(self)

    def __enter__(self) -> _Bar:
        return self

    def __exit__(self, *_exc: object) -> None:
        return None

    def update(self, n: int = 1) -> None:
        self.n += n


def test_progress_counts_completions_in_any_order(
    study: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def reversed_map(
        fn: Callable[[SessionJob], Any], items: list[SessionJob], _spec: Any, *, progress: Any, **_kw: Any
    ) -> list[Any]:
        done = {}
        for i in reversed(range(len(items))):  # the last session finishes first
            done[i] = fn(items[i])
            progress(1)
        return [done[i] for i in range(len(items))]

    _Bar.seen.clear()
    monkeypatch.setattr(run_module, "tqdm", _Bar)
    monkeypatch.setattr(run_module, "map_ordered", reversed_map)
    result = run(_config(study, tmp_path / "ds", progress=True))
    (bar,) = _Bar.seen
    assert bar.total == bar.n == result.sessions == len(PPIDS)
