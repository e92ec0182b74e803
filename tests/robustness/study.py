"""Small studies to break, and the helpers the robustness tests share: copies, ingest runs, tree digests."""

from __future__ import annotations

import hashlib
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

from stages.ingest import IngestConfig, run
from stages.ingest.report import IngestResult
from stages.simulate import SimulateConfig
from stages.simulate import run as simulate

REPO = Path(__file__).resolve().parents[2]
SAMPLE_EXPERIMENT = "scenario1_keyboard"
SAMPLE_PPID = "P_190607133219"
_HASH_LIMIT = 64 * 2**20


def simulate_study(
    out: Path,
    *,
    participants: int = 2,
    training: int = 2,
    test: int = 2,
    seed: int = 7,
    build: str = "release",
) -> tuple[Path, Path]:
    """A simulated DeFINE study under ``out/raw`` and its ground truth ``out/truth.json``."""
    raw, truth = out / "raw", out / "truth.json"
    simulate(
        SimulateConfig(
            out=raw,
            truth_out=truth,
            participants=participants,
            seed=seed,
            build=build,
            n_training=training,
            n_testing=test,
            progress=False,
        )
    )
    return raw, truth


def copy_tree(src: Path, dst: Path) -> Path:
    """A writable copy of ``src`` at ``dst`` (the shared sample is read-only on disk)."""
    shutil.copytree(src, dst, symlinks=True)
    for path in [dst, *dst.rglob("*")]:
        if not path.is_symlink():
            path.chmod(0o755 if path.is_dir() else 0o644)
    return dst


def copy_sample(define_sample: Path, raw: Path) -> Path:
    """The real DeFINE session as ``raw/scenario1_keyboard/P_.../S001``; return the session folder."""
    copy_tree(define_sample / SAMPLE_EXPERIMENT, raw / SAMPLE_EXPERIMENT)
    return raw / SAMPLE_EXPERIMENT / SAMPLE_PPID / "S001"


def ingest(raw: Path, out: Path, key: Path, **options: object) -> IngestResult:
    """``miracle ingest`` in this process (serial executor, no progress bar)."""
    options.setdefault("new_key", True)
    options.setdefault("executor", "serial")
    options.setdefault("progress", False)
    return run(IngestConfig(raw=raw, out=out, key=key, **options))  # type: ignore[arg-type]


def ingest_argv(raw: Path, out: Path, key: Path, *extra: str) -> list[str]:
    """The ``python -m pipeline ingest`` command line for a subprocess."""
    return [sys.executable, "-m", "pipeline", "ingest", str(raw), "--out", str(out), "--key", str(key),
            "--no-progress", "--executor", "serial", *extra]  # fmt: skip


def run_cli(argv: list[str], timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """Run ``argv`` from the repo root and capture its output."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.run(
        argv, cwd=REPO, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )


def tree_digest(folder: Path, *, skip: tuple[str, ...] = ()) -> dict[str, str]:
    """``{relative path: what it is}`` of everything below ``folder``: file SHA-256, symlink target, or
    file type; entries under a relative path in ``skip`` are left out. Shows any write or removal."""
    found: dict[str, str] = {}
    for top, dirs, files in os.walk(folder, followlinks=False):
        for name in sorted(dirs + files):
            path = Path(top) / name
            rel = path.relative_to(folder).as_posix()
            if any(rel == s or rel.startswith(s + "/") for s in skip):
                continue
            info = path.lstat()
            if stat.S_ISLNK(info.st_mode):
                found[rel] = "link:" + str(path.readlink())
            elif stat.S_ISREG(info.st_mode) and info.st_size > _HASH_LIMIT:  # sparse giants: size, mtime
                found[rel] = f"big:{info.st_size}:{info.st_mtime_ns}"
            elif stat.S_ISREG(info.st_mode):
                found[rel] = hashlib.sha256(path.read_bytes()).hexdigest()
            else:
                found[rel] = f"mode:{stat.S_IFMT(info.st_mode):o}"
        dirs[:] = [
            d for d in dirs if not any((Path(top) / d).relative_to(folder).as_posix() == s for s in skip)
        ]
    return found


def temporaries(folder: Path) -> list[Path]:
    """Leftover ``.tmp-*`` files or folders of an interrupted write below ``folder``."""
    return sorted(p for p in Path(folder).rglob(".tmp-*"))
