"""Adding sessions (``miracle ingest --add``): earlier pseudonyms and files unchanged, new episodes
appended, manifest refreshed, a different key refused."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from stages.common.io.episode_io import read_manifest
from stages.ingest import IngestConfig, run
from stages.ingest.errors import KeyFileError, NothingIngestedError
from stages.simulate import SimulateConfig
from stages.simulate import run as simulate
from stages.verify import verify_dataset


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, Path]:
    """A simulated study of 4 participants split into two raw folders (2 sessions each) and a key."""
    root = tmp_path_factory.mktemp("add")
    raw = root / "raw"
    simulate(
        SimulateConfig(
            out=raw,
            truth_out=root / "truth.json",
            participants=4,
            seed=5,
            n_training=2,
            n_testing=2,
            random_goal_share=0.0,
            progress=False,
        )
    )
    sessions = sorted(p.parent for p in raw.rglob("trial_results.csv"))
    assert len(sessions) == 4
    first, second = root / "first", root / "second"
    for target, chosen in ((first, sessions[:2]), (second, sessions[2:])):
        for folder in chosen:
            shutil.copytree(folder, target / folder.relative_to(raw))
    (root / "key").write_text("b" * 64)
    return first, second, root / "key"


def _files(dataset: Path) -> dict[str, bytes]:
    return {p.relative_to(dataset).as_posix(): p.read_bytes() for p in (dataset / "episodes").iterdir()}


def test_added_sessions_append_and_keep_earlier_files(study: tuple[Path, Path, Path], tmp_path: Path) -> None:
    first, second, key = study
    out = tmp_path / "dataset"
    run(IngestConfig(raw=first, out=out, key=key, progress=False))
    before, manifest_before = _files(out), read_manifest(out)
    result = run(IngestConfig(raw=second, out=out, key=key, progress=False, add=True))
    after, manifest = _files(out), read_manifest(out)
    assert result.episodes == 8
    assert {k: after[k] for k in before} == before, "earlier episode files are byte-identical"
    assert (
        len(after) == 16 and manifest["counts"]["episodes"] == 16 and manifest["counts"]["participants"] == 4
    )
    assert manifest["counts"]["sessions"] == 4
    old_entries = [e for e in manifest["episodes"] if e["path"] in before]
    assert old_entries == manifest_before["episodes"], "earlier entries (pseudonyms, hashes) are unchanged"
    assert [r["path"] for r in manifest["reports"]] == [
        "reports/ingest_report.json",
        "reports/ingest_report_2.json",
    ]
    assert verify_dataset(out).findings == ()
    # the same dataset from both folders at once has the same pseudonyms and episode names
    together = tmp_path / "together"
    for raw in (first, second):
        shutil.copytree(raw, together, dirs_exist_ok=True)
    run(IngestConfig(raw=together, out=tmp_path / "whole", key=key, progress=False))
    assert {e["path"] for e in read_manifest(tmp_path / "whole")["episodes"]} == set(after)


def test_add_refuses_another_key_and_nothing_new(study: tuple[Path, Path, Path], tmp_path: Path) -> None:
    first, _second, key = study
    out = tmp_path / "dataset"
    run(IngestConfig(raw=first, out=out, key=key, progress=False))
    before = _files(out)
    other = tmp_path / "other.key"
    other.write_text("c" * 64)
    with pytest.raises(KeyFileError, match=r"other.key: not the key .* was made with \(key check differs\)"):
        run(IngestConfig(raw=first, out=out, key=other, progress=False, add=True))
    with pytest.raises(
        NothingIngestedError, match="nothing to add, the dataset already holds all 2 of its sessions"
    ):
        run(IngestConfig(raw=first, out=out, key=key, progress=False, add=True))
    assert _files(out) == before
    with pytest.raises(NothingIngestedError, match="holds no readable dataset to add to"):
        run(IngestConfig(raw=first, out=tmp_path / "empty", key=key, progress=False, add=True))
