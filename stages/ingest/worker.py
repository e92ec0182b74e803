"""What a worker process runs: read one session (read-only), process it, write its episode files.

Only :class:`~stages.ingest.session.SessionJob` values travel to a worker: paths, the participant's
pseudonym, quasi-identifiers and ground truth; never the key.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

from stages.common.io.atomic import atomic_write_bytes
from stages.common.io.hashing import sha256_file
from stages.ingest.discover import load_session
from stages.ingest.session import EpisodeOut, SessionJob, SessionOutcome, keeps_an_episode, process_session

__all__ = ["run_session_job", "screen_session_job", "write_episode_file"]


def screen_session_job(job: SessionJob) -> bool:
    """The cheap first pass: whether the session keeps at least one episode (nothing is written)."""
    return keeps_an_episode(load_session(job.ref, job.raw), job)


@contextmanager
def _without_cyclic_gc() -> Iterator[None]:
    """Pause the cyclic garbage collector: encoding a session allocates some 10^5 small objects, none in a
    cycle (reference counting frees them), and the collector would otherwise sweep them and every other
    live object over and over (~8% of ingest's CPU time)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def run_session_job(job: SessionJob) -> SessionOutcome:
    """Read the session, process it, and write its episodes if ``job.out`` is set.

    Files are written by one background thread while the next trial is encoded (the fsync of an atomic
    write waits on the disk, not the CPU); every write is awaited, and its error raised, before returning.
    """
    with _without_cyclic_gc():
        return _run_session_job(job)


def _run_session_job(job: SessionJob) -> SessionOutcome:
    files = load_session(job.ref, job.raw)
    out = job.out
    if out is None:
        return process_session(files, job)
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="episode-writer") as writer:
        pending: list[Future[None]] = []

        def write(episode: EpisodeOut) -> None:
            pending.append(
                writer.submit(
                    write_episode_file, out, episode.episode_id, episode.blob, episode.entry["sha256"]
                )
            )

        outcome = process_session(files, job, on_episode=write)
        for future in pending:
            future.result()
    stripped = tuple(replace(e, blob=b"") for e in outcome.episodes)
    return replace(outcome, episodes=stripped)


def write_episode_file(out: Path, episode_id: str, blob: bytes, sha256: str) -> None:
    """Write ``out/episodes/<episode_id>.mcap`` atomically, unless it already holds exactly these bytes."""
    path = Path(out) / "episodes" / f"{episode_id}.mcap"
    if path.is_file() and path.stat().st_size == len(blob) and sha256_file(path) == sha256:
        return
    atomic_write_bytes(path, blob)
