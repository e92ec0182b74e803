"""One session -> its episodes' bytes, its rejections and its report entry: a pure function.

:func:`process_session` depends only on the session's file contents, the participant's pseudonym (computed
once, in the parent process: the key never reaches a worker), the participant's (already k-anonymised)
quasi-identifiers and the ground truth, so it runs in any worker and reruns give the same bytes. No raw
identifier leaves it: sources are described as ``<pseudonym> S<sss> T<ttt>``.

The concerns, in order: :func:`plan_session` reads what the session's own files say (settings, results,
notes, or why every file is rejected); :func:`candidates` checks each movement file's name and trial number
against that plan; :func:`process_session` assembles and encodes the candidates; :func:`keeps_an_episode`
is the cheap first pass that tells, before anything is written, whether a session gives any episode.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from stages.common.io.episode_io import encode_episode
from stages.common.io.hashing import sha256_bytes
from stages.ingest.assemble import TrialContext, assemble_episode
from stages.ingest.discover import SessionFiles, SessionRef
from stages.ingest.movement import parse_movement
from stages.ingest.parse import RejectedFile, count_log_lines, parse_settings, parse_trial_results
from stages.ingest.settings import SessionSettings, normalise_settings
from stages.ingest.truth import TrialTruth

__all__ = [
    "NO_QUASI_IDENTIFIERS",
    "Candidate",
    "EpisodeOut",
    "SessionJob",
    "SessionOutcome",
    "SessionPlan",
    "SessionReport",
    "candidates",
    "keeps_an_episode",
    "plan_session",
    "process_session",
]

_TRIAL = re.compile(r"player_movement_T(\d{1,3})\.csv")
_SCENARIO = re.compile(r"scenario[0-9]{1,3}")
LOCOMOTIONS = ("keyboard", "controller", "headbob", "teleport", "walking", "armswing")
NO_QUASI_IDENTIFIERS: dict[str, str | None] = {"age_band": None, "gender": None, "degree": None}


@dataclass(frozen=True)
class SessionJob:
    """A unit of work for a worker: where the session is, and everything else it needs. With ``out``
    the worker writes the episodes into ``out/episodes`` itself and returns them without their bytes."""

    ref: SessionRef
    raw: Path
    participant: str
    quasi_identifiers: dict[str, str | None]
    truth: dict[int, TrialTruth]
    goal_tolerance_m: float
    out: Path | None = None

    @property
    def label(self) -> str:
        """How errors name the job (pseudonym and session number only)."""
        return f"session {self.participant} S{self.ref.session or 0:03d}"


@dataclass(frozen=True)
class EpisodeOut:
    """One encoded episode and its manifest entry."""

    episode_id: str
    blob: bytes
    entry: dict[str, Any]
    meta: dict[str, Any]


@dataclass(frozen=True)
class SessionReport:
    """A session's entry in ``reports/ingest_report.json`` (schema ``miracle.ingest_report``)."""

    participant: str
    session: int
    complete: bool
    marked_bad: bool
    settings_keys: tuple[str, ...]
    movement_files: int
    episodes: int
    rejected: int
    log_lines: dict[str, int]

    def as_json(self) -> dict[str, Any]:
        """The report entry as the schema has it."""
        return {
            "participant": self.participant,
            "session": self.session,
            "complete": self.complete,
            "marked_bad": self.marked_bad,
            "settings_keys": list(self.settings_keys),
            "movement_files": self.movement_files,
            "episodes": self.episodes,
            "rejected": self.rejected,
            "log_lines": dict(self.log_lines),
        }


@dataclass(frozen=True)
class SessionOutcome:
    """What a session gave: episodes, rejections ``{source, reason}`` and the report entry."""

    episodes: tuple[EpisodeOut, ...]
    rejected: tuple[dict[str, str], ...]
    report: SessionReport

    @classmethod
    def rejected_whole(cls, participant: str, session: int, files: int, reason: str) -> SessionOutcome:
        """A session none of whose ``files`` movement files is read (e.g. a repeated session)."""
        rejected = tuple(
            {"source": f"{participant} S{session:03d} file {n}", "reason": reason}
            for n in range(1, files + 1)
        )
        report = SessionReport(participant, session, False, False, (), files, 0, len(rejected), {})
        return cls((), rejected, report)


@dataclass(frozen=True)
class SessionPlan:
    """What a session's own files say before any trial is read. ``reason`` rejects every movement file."""

    participant: str
    session: int
    prefix: str
    scenario: str
    locomotion: str
    results: dict[int, dict[str, str]] | None
    marked_bad: bool
    settings: SessionSettings | None
    reason: str | None


@dataclass(frozen=True)
class Candidate:
    """A movement file that passed the session's checks, with the context of its trial."""

    name: str
    source: str
    context: TrialContext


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


def _settings(files: SessionFiles) -> tuple[SessionSettings | None, str | None]:
    try:
        settings = normalise_settings(
            parse_settings(files.files["scenarioSettings.json"]),
            parse_settings(files.files["environmentSettings.json"]),
        )
    except RejectedFile as err:
        return None, err.reason
    return settings, None


def plan_session(files: SessionFiles, participant: str) -> SessionPlan:
    """The session-level facts and checks (shape, notes, settings) of ``files``."""
    ref = files.ref
    session = ref.session or 0
    marked_bad = _marked_bad(parse_settings(files.files["notes.json"]))
    scenario, locomotion = _scenario_and_locomotion(
        ref.experiment, parse_settings(files.files["locomotionSettings.json"])
    )
    settings: SessionSettings | None = None
    reason: str | None = None
    if ref.session is None:
        reason = "folder is not <experiment>/<ppid>/S<nnn>"
    elif marked_bad:
        reason = "session marked as bad in notes.json"
    else:
        settings, reason = _settings(files)
    return SessionPlan(
        participant=participant,
        session=session,
        prefix=f"{participant} S{session:03d}" if ref.session is not None else participant,
        scenario=scenario,
        locomotion=locomotion,
        results=parse_trial_results(files.files["trial_results.csv"]),
        marked_bad=marked_bad,
        settings=settings,
        reason=reason,
    )


def _check_file(
    files: SessionFiles, plan: SessionPlan, name: str, trial: int | None, seen: set[int]
) -> str | None:
    """Why the movement file ``name`` (of ``trial``) is rejected before it is read, or None."""
    if plan.reason is not None or plan.settings is None:
        return plan.reason or "settings unknown"
    if name in files.unreadable:
        return f"movement file {files.unreadable[name]}"
    if trial is None:
        return "file name is not player_movement_T<ttt>.csv"
    if trial in seen:
        return "another movement file has the same trial number"
    seen.add(trial)
    if plan.results is not None and plan.results.get(trial) is None:
        return "no usable row for this trial in trial_results.csv"
    return None


def candidates(
    files: SessionFiles, job: SessionJob, plan: SessionPlan
) -> Iterator[Candidate | dict[str, str]]:
    """Each movement file in order: a :class:`Candidate`, or its rejection ``{source, reason}``."""
    seen: set[int] = set()
    for number, name in enumerate(files.ref.movement_files, 1):
        match = _TRIAL.fullmatch(name)
        trial = int(match.group(1)) if match else None
        source = f"{plan.prefix} T{trial:03d}" if trial is not None else f"{plan.prefix} file {number}"
        reason = _check_file(files, plan, name, trial, seen)
        if reason is not None:
            yield {"source": source, "reason": reason}
            continue
        assert trial is not None and plan.settings is not None  # _check_file saw to both
        context = TrialContext(
            participant=plan.participant,
            session=plan.session,
            trial=trial,
            scenario=plan.scenario,
            locomotion=plan.locomotion,
            settings=plan.settings,
            result=plan.results.get(trial) if plan.results is not None else None,
            quasi_identifiers=job.quasi_identifiers,
            truth=job.truth.get(trial),
            goal_tolerance_m=job.goal_tolerance_m,
        )
        yield Candidate(name, source, context)


def _episode(files: SessionFiles, candidate: Candidate) -> EpisodeOut:
    data = assemble_episode(parse_movement(files.movement[candidate.name]), candidate.context)
    blob = encode_episode(data)
    meta = data.meta
    stim_rows = meta["stimulus"]["rows"] + sum(fly["rows"] for fly in meta["stimulus"]["flies"])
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
        # /tf, /scene, /episode, then per row the pose, the raw row and the flies
        "messages": 3 + 2 * meta["rows"]["kept"] + stim_rows,
        "duration_s": meta["duration_s"],
    }
    return EpisodeOut(meta["episode_id"], blob, entry, meta)


def process_session(
    files: SessionFiles, job: SessionJob, on_episode: Callable[[EpisodeOut], None] | None = None
) -> SessionOutcome:
    """Parse, clean, anonymise and encode every trial of one session (see the module docstring).
    ``on_episode`` is called with each episode as soon as it is encoded (the worker's file writer)."""
    plan = plan_session(files, job.participant)
    episodes: list[EpisodeOut] = []
    rejected: list[dict[str, str]] = []
    for candidate in candidates(files, job, plan):
        if not isinstance(candidate, Candidate):
            rejected.append(candidate)
            continue
        try:
            episodes.append(_episode(files, candidate))
        except RejectedFile as err:
            rejected.append({"source": candidate.source, "reason": err.reason})
            continue
        if on_episode is not None:
            on_episode(episodes[-1])
    report = SessionReport(
        participant=job.participant,
        session=plan.session,
        complete=plan.results is not None,
        marked_bad=plan.marked_bad,
        settings_keys=plan.settings.keys_used if plan.settings else (),
        movement_files=len(files.ref.movement_files),
        episodes=len(episodes),
        rejected=len(rejected),
        log_lines=count_log_lines(files.files["log.csv"]),
    )
    return SessionOutcome(tuple(episodes), tuple(rejected), report)


def keeps_an_episode(files: SessionFiles, job: SessionJob) -> bool:
    """Whether :func:`process_session` would keep at least one episode of the session: the same checks and
    assembly, stopping at the first trial that passes (nothing is encoded or written)."""
    plan = plan_session(files, job.participant)
    for candidate in candidates(files, job, plan):
        if isinstance(candidate, Candidate):
            try:
                assemble_episode(parse_movement(files.movement[candidate.name]), candidate.context)
            except RejectedFile:
                continue
            return True
    return False
