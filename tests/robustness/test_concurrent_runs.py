"""Two runs on the same output folder at once: the second is refused with a clear lock error, never
interleaved, and the first run's dataset is untouched; a run killed while holding the lock leaves none
behind (``flock`` dies with the process)."""

from __future__ import annotations

import signal
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from pipeline.cli import main
from stages.common.io.lock import output_lock
from tests.robustness.study import REPO, ingest, ingest_argv, run_cli, temporaries, tree_digest

_LOCKED = "another run is writing to this folder"


def _refused(done: subprocess.CompletedProcess[str]) -> None:
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1 and _LOCKED in lines[0] and lines[0].startswith("miracle ingest: error: "), lines


def test_second_run_is_refused_while_the_lock_is_held(
    sim_study: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    note: Callable[..., None],
) -> None:
    """The lock is held here (``flock`` locks of two open files conflict within one process too)."""
    raw, _ = sim_study
    key, out = tmp_path / "key", tmp_path / "out"
    ingest(raw, out, key)
    before = tree_digest(out)
    with output_lock(out):
        code = main(ingest_argv(raw, out, key)[3:])
    _refused(subprocess.CompletedProcess([], code, "", capsys.readouterr().err))
    note(concurrent_refusals=1)
    assert tree_digest(out) == before


def test_run_started_while_another_is_mid_write_is_refused_and_the_lock_dies_with_it(
    sim_study: tuple[Path, Path], tmp_path: Path, note: Callable[..., None]
) -> None:
    """A stalls inside its write phase (holding the lock); B, started then, is refused at once. A is
    killed; C then runs and its dataset equals an uninterrupted run's."""
    raw, _ = sim_study
    key, out = tmp_path / "key", tmp_path / "out"
    ingest(raw, tmp_path / "reference", key)
    first = subprocess.Popen(
        [sys.executable, "-m", "tests.robustness.killpoint", "-3", *ingest_argv(raw, out, key)[3:]],
        cwd=REPO,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert first.stderr is not None
        assert first.stderr.readline().strip() == "killpoint stalled"
        _refused(run_cli(ingest_argv(raw, out, key)))
        assert first.poll() is None, "the first run must still be running (and holding the lock)"
    finally:
        first.send_signal(signal.SIGKILL)
        first.communicate(timeout=60)
    note(concurrent_refusals=1, kills_survived=1)
    ingest(raw, out, key, new_key=False)
    assert temporaries(out) == []
    assert tree_digest(out) == tree_digest(tmp_path / "reference")
