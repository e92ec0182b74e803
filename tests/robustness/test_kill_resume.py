"""SIGKILL the ingest at random points; every rerun completes, leaves no temporary and matches an
uninterrupted run byte for byte.

Two kinds of kill, both of a real subprocess:

- at a random file-system event (``tests.robustness.killpoint``: an empty new file, a torn write before
  fsync, just before or after the rename, the sweep of stale files), which lands every kill inside the
  phase that writes;
- at a random time during ``python -m pipeline ingest`` (uniform over an uninterrupted run's duration).

Each killed run starts from a random state: no output, a complete earlier dataset, or what an earlier
killed run left. Killed runs go in parallel batches (their start-up dominates), reruns in this process.
"""

from __future__ import annotations

import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from tests.robustness.study import (
    REPO,
    copy_tree,
    ingest,
    ingest_argv,
    run_cli,
    simulate_study,
    temporaries,
    tree_digest,
)

BATCH = 6


def _popen(argv: list[str]) -> subprocess.Popen[bytes]:
    env = {"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"}
    return subprocess.Popen(argv, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def _killpoint_argv(n: int, raw: Path, out: Path, key: Path) -> list[str]:
    return [sys.executable, "-m", "tests.robustness.killpoint", str(n), *ingest_argv(raw, out, key)[3:]]


def _counted(proc: subprocess.Popen[bytes]) -> int:
    """The event count a ``killpoint 0`` run printed."""
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err.decode()[-2000:]
    return int(err.decode().rsplit("killpoint events=", 1)[1].split()[0])


def _prepare(out: Path, state: str, reference: Path) -> None:
    """Put ``out`` into ``state``: absent, a complete dataset, or as the last kill left it."""
    if state == "absent":
        shutil.rmtree(out, ignore_errors=True)
    elif state == "complete":
        shutil.rmtree(out, ignore_errors=True)
        copy_tree(reference, out)


def _soak_or_quick(kills: int, seed: int) -> list[tuple[str, int, str]]:
    """``kills`` plans ``(kind, value, start state)``: mostly event kills, every fifth a timed one."""
    rng = np.random.default_rng(seed)
    states = ("absent", "complete", "previous")
    return [
        ("timed" if i % 5 == 4 else "event", int(rng.integers(1 << 30)), states[int(rng.integers(3))])
        for i in range(kills)
    ]


def kill_and_resume(
    sim: tuple[Path, Path], tmp: Path, kills: int, seed: int, note: Callable[..., None]
) -> None:
    raw, _ = sim
    key = tmp / "secrets" / "key"
    reference = tmp / "reference"
    ingest(raw, reference, key)
    want = tree_digest(reference)
    # file-system events of a run from no output and from a complete dataset (unchanged episodes are
    # not rewritten, so a complete start has the fewest; a killed run's leftovers lie in between)
    # (both counts and the timing of a plain run go in parallel: start-up dominates them)
    copy_tree(reference, tmp / "counted-complete")
    counting = [_popen(_killpoint_argv(0, raw, tmp / f"counted-{s}", key)) for s in ("absent", "complete")]
    started = time.monotonic()
    assert run_cli(ingest_argv(raw, tmp / "timed", key)).returncode == 0
    duration = time.monotonic() - started
    n_events = dict(zip(("absent", "complete"), (_counted(proc) for proc in counting), strict=True))
    n_events["previous"] = n_events["absent"]
    plans = _soak_or_quick(kills, seed)
    survived = finished_first = 0
    for lo in range(0, len(plans), BATCH):
        batch = plans[lo : lo + BATCH]
        procs = []
        for j, (kind, value, state) in enumerate(batch):
            out = tmp / f"out{j}"
            _prepare(out, state, reference)
            if kind == "event":
                procs.append(_popen(_killpoint_argv(1 + value % n_events[state], raw, out, key)))
            else:
                procs.append(_popen(ingest_argv(raw, out, key)))
        begun = time.monotonic()
        for (kind, value, _), proc in zip(batch, procs, strict=True):
            if kind == "timed":
                delay = (value % 1000) / 1000 * 0.8 * duration  # timed beside the counting runs: slower
                time.sleep(max(0.0, begun + delay - time.monotonic()))
                proc.send_signal(signal.SIGKILL)
        for (kind, value, state), proc in zip(batch, procs, strict=True):
            _, err = proc.communicate(timeout=300)
            if proc.returncode == -signal.SIGKILL:
                survived += 1
            else:  # a timed kill after the run ended, or an event past the end of a resumed run
                assert proc.returncode == 0, (kind, value, state, err.decode()[-2000:])
                assert kind == "timed" or state == "previous", (kind, value, state)
                finished_first += 1
        for j in range(len(batch)):
            out = tmp / f"out{j}"
            ingest(raw, out, key, new_key=False)
            assert temporaries(out) == [], f"rerun left temporaries: {temporaries(out)}"
            assert tree_digest(out) == want, f"rerun after kill {lo + j} differs from an uninterrupted run"
    note(kills_survived=survived, kills_after_completion=finished_first, event_points=n_events["absent"])


@pytest.mark.slow
def test_sigkill_at_random_points_then_rerun_is_byte_identical(
    sim_study: tuple[Path, Path], tmp_path: Path, note: Callable[..., None]
) -> None:
    kill_and_resume(sim_study, tmp_path, kills=12, seed=20261212, note=note)


@pytest.mark.soak
def test_soak_many_kills(sim_study: tuple[Path, Path], tmp_path: Path, note: Callable[..., None]) -> None:
    kill_and_resume(sim_study, tmp_path, kills=200, seed=6, note=note)


def test_sigkill_while_creating_the_key_leaves_no_unusable_key(
    sim_study: tuple[Path, Path], tmp_path: Path, note: Callable[..., None]
) -> None:
    """A kill at the key's first events (its file opened, its bytes torn before fsync) must not leave a
    key file that blocks every later run or silently holds half a key."""
    raw, _ = sim_study
    keys = {event: tmp_path / f"k{event}" / "pseudonym.key" for event in (1, 2)}
    procs = {
        e: _popen([*_killpoint_argv(e, raw, tmp_path / f"out{e}", k), "--new-key"]) for e, k in keys.items()
    }
    for event, key in keys.items():
        out = tmp_path / f"out{event}"
        procs[event].communicate(timeout=300)
        assert procs[event].returncode == -signal.SIGKILL
        note(kills_survived=1)
        if key.exists():  # a key that exists must be whole: 64 hex digits and a newline
            assert len(key.read_bytes().strip()) == 64, f"kill at event {event} left a partial key"
        ingest(raw, out, key, new_key=True)  # the rerun (in this process: the same stage code)
        assert key.stat().st_mode & 0o777 == 0o600
        assert len(key.read_bytes().strip()) == 64


@pytest.mark.slow
def test_sigkill_during_add_then_rerun_adds_exactly_once(
    sim_study: tuple[Path, Path], tmp_path: Path, note: Callable[..., None]
) -> None:
    """``ingest --add`` killed at random events: the earlier dataset's files are untouched, and the rerun
    ends byte-identical to an uninterrupted ``--add``."""
    raw, _ = sim_study
    more, _ = simulate_study(tmp_path / "more", participants=1, seed=99)
    key, base = tmp_path / "key", tmp_path / "base"
    ingest(raw, base, key)
    earlier = tree_digest(base, skip=("manifest.json", ".lock"))
    old_manifest = tree_digest(base)["manifest.json"]
    copy_tree(base, tmp_path / "reference")
    ingest(more, tmp_path / "reference", key, new_key=False, add=True)
    want = tree_digest(tmp_path / "reference")
    copy_tree(base, tmp_path / "counted")
    n_events = _counted(_popen([*_killpoint_argv(0, more, tmp_path / "counted", key), "--add"]))
    rng = np.random.default_rng(4)
    points = sorted({int(n) for n in rng.integers(1, n_events + 1, size=4)})
    procs = []
    for n in points:
        copy_tree(base, tmp_path / f"add{n}")
        procs.append(_popen([*_killpoint_argv(n, more, tmp_path / f"add{n}", key), "--add"]))
    for n, proc in zip(points, procs, strict=True):
        proc.communicate(timeout=300)
        assert proc.returncode == -signal.SIGKILL, n
        out = tmp_path / f"add{n}"
        now = tree_digest(out)
        assert all(now.get(rel) == digest for rel, digest in earlier.items()), f"kill at {n} changed a file"
        assert now["manifest.json"] in {old_manifest, want["manifest.json"]}, "manifest neither old nor new"
        ingest(more, out, key, new_key=False, add=True)
        assert temporaries(out) == []
        assert tree_digest(out) == want, f"--add after a kill at event {n} differs"
    note(kills_survived=len(points))
