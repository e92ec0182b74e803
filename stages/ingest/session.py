"""One session -> its episodes' bytes, its rejections and its report entry: a pure function.

:func:`process_session` depends only on the session's file contents, the key bytes, the participant's
(already k-anonymised) quasi-identifiers and the ground truth, so it runs in any worker and reruns give
the same bytes. No raw identifier leaves it: sources are described as ``<pseudonym> S<sss> T<ttt>``.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from stages.common.io.atomic import atomic_write_bytes
from stages.common.io.episode_io import encode_episode
from stages.common.io.hashing import sha256_bytes, sha256_file
from stages.ingest.anonymise import pseudonym
from stages.ingest.assemble import TrialContext, assemble_episode
from stages.ingest.discover import SessionFiles, SessionRef, load_session
from stages.ingest.movement import parse_movement
from stages.ingest.parse import RejectedFile, count_log_lines, parse_settings, parse_trial_results
from stages.ingest.settings import SessionSettings, normalise_settings

__all__ = ["EpisodeOut", "SessionJob", "SessionOutcome", "process_session", "run_session_job"]

_TRIAL = re.compile(r"player_movement_T(\d{1,3})\.csv")
_SCENARIO = re.compile(r"scenario[0-9]{1,3}")
LOCOMOTIONS = ("keyboard", "controller", "headbob", "teleport", "walking", "armswing")


@dataclass(frozen=True)
class SessionJob:
    """A unit of work for a worker: where the session is, and everything else it needs. With ``out``
    the worker writes the episodes into ``out/episodes`` itself and returns them without their bytes."""

    ref: SessionRef
    raw: Path
    key: bytes = field(repr=False)
    quasi_identifiers: dict[str, str | None]
    truth: dict[int, tuple[float, float]]
    goal_tolerance_m: float
    out: Path | None = None


@dataclass(frozen=True)
class EpisodeOut:
    """One encoded episode and its manifest entry."""

    episode_id: str
    blob: bytes
    entry: dict[str, Any]
    meta: dict[str, Any]


@dataclass(frozen=True)
class SessionOutcome:
    """What a session gave: episodes, rejections ``{source, reason}`` and the report entry."""

    episodes: tuple[EpisodeOut, ...]
    rejected: tuple[dict[str, str], ...]
    report: dict[str, Any]


def _scenario_and_locomotion(experiment: str, locomotion: dict[str, Any] | None) -> tuple[str, str]:
    head, _, tail = experiment.rpartition("_")
    scenario = head if _SCENARIO.fullmatch(head) else "other"
    chosen = locomotion.get("locomotion") if locomotion else None
    for candidate in (chosen, tail):
        if isinstance(candidate, str) and candidate in LOCOMOTIONS:
            return scenario, candidate
    return scenario, "other"


def _marked_bad(notes: dict[str, Any] | None) -> bool:
    return bool(notes) and notes.get("session_marked_as_bad") is True  # type: ignore[union-attr]


def _episode(files: SessionFiles, name: str, ctx: TrialContext) -> EpisodeOut:
    data = assemble_episode(parse_movement(files.movement[name]), ctx)
    blob = encode_episode(data)
    meta = data.meta
    stim_rows = meta["stimulus"]["rows"]
    entry = {
        "path": f"episodes/{meta['episode_id']}.mcap",
        "sha256": sha256_bytes(blob),
        "participant": meta["participant"],
        "session": meta["session"],
        "trial": meta["trial"],
        "block": meta["block"],
        "block_name": meta["block_name"],
        "tier": None,
        "rows": meta["rows"]["kept"],
        "source_rows": meta["rows"]["source"],
        "messages": 3 + 2 * meta["rows"]["kept"] + stim_rows,  # /tf, /scene, /episode
        "duration_s": meta["duration_s"],
    }
    return EpisodeOut(meta["episode_id"], blob, entry, meta)


def process_session(
    files: SessionFiles, job: SessionJob, on_episode: Callable[[EpisodeOut], None] | None = None
) -> SessionOutcome:
    """Parse, clean, anonymise and encode every trial of one session (see the module docstring).
    ``on_episode`` is called with each episode as soon as it is encoded (the worker's file writer)."""
    ref = files.ref
    who = pseudonym(job.key, ref.ppid)
    session = ref.session or 0
    prefix = f"{who} S{session:03d}" if ref.session is not None else who
    notes = parse_settings(files.files["notes.json"])
    results = parse_trial_results(files.files["trial_results.csv"])
    scenario, locomotion = _scenario_and_locomotion(
        ref.experiment, parse_settings(files.files["locomotionSettings.json"])
    )
    session_reason: str | None = None
    settings: SessionSettings | None = None
    if ref.session is None:
        session_reason = "folder is not <experiment>/<ppid>/S<nnn>"
    elif _marked_bad(notes):
        session_reason = "session marked as bad in notes.json"
    else:
        try:
            settings = normalise_settings(
                parse_settings(files.files["scenarioSettings.json"]),
                parse_settings(files.files["environmentSettings.json"]),
            )
        except RejectedFile as err:
            session_reason = err.reason
    episodes: list[EpisodeOut] = []
    rejected: list[dict[str, str]] = []
    seen_trials: set[int] = set()
    for number, name in enumerate(ref.movement_files, 1):
        match = _TRIAL.fullmatch(name)
        source = f"{prefix} T{int(match.group(1)):03d}" if match else f"{prefix} file {number}"
        if session_reason is not None or settings is None:
            rejected.append({"source": source, "reason": session_reason or "settings unknown"})
            continue
        if name in files.unreadable:
            rejected.append({"source": source, "reason": f"movement file {files.unreadable[name]}"})
            continue
        if match is None:
            rejected.append({"source": source, "reason": "file name is not player_movement_T<ttt>.csv"})
            continue
        trial = int(match.group(1))
        if trial in seen_trials:
            rejected.append({"source": source, "reason": "another movement file has the same trial number"})
            continue
        seen_trials.add(trial)
        result = results.get(trial) if results is not None else None
        if results is not None and result is None:
            rejected.append({"source": source, "reason": "no usable row for this trial in trial_results.csv"})
            continue
        ctx = TrialContext(
            participant=who,
            session=session,
            trial=trial,
            scenario=scenario,
            locomotion=locomotion,
            settings=settings,
            result=result,
            quasi_identifiers=job.quasi_identifiers,
            true_goal=job.truth.get(trial),
            goal_tolerance_m=job.goal_tolerance_m,
        )
        try:
            episodes.append(_episode(files, name, ctx))
            if on_episode is not None:
                on_episode(episodes[-1])
        except RejectedFile as err:
            rejected.append({"source": source, "reason": err.reason})
    report = {
        "participant": who,
        "session": session,
        "complete": results is not None,
        "marked_bad": _marked_bad(notes),
        "settings_keys": list(settings.keys_used) if settings else [],
        "movement_files": len(ref.movement_files),
        "episodes": len(episodes),
        "rejected": len(rejected),
        "log_lines": count_log_lines(files.files["log.csv"]),
    }
    return SessionOutcome(tuple(episodes), tuple(rejected), report)


def run_session_job(job: SessionJob) -> SessionOutcome:
    """Worker entry point: read the session (read-only), process it, and write its episodes if asked.

    Files are written by one background thread while the next trial is encoded (the fsync of an atomic
    write waits on the disk, not the CPU); every write is awaited, and its error raised, before returning.
    """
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
