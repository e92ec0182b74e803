"""``run(IngestConfig) -> IngestResult``: raw DeFINE study folder -> anonymised MCAP dataset.

1. Load (or, with ``--new-key``, create) the pseudonym key; discover the sessions; compute every
   participant's pseudonym once, here (the key never leaves this process); load the ground truth.
   Sessions repeating another folder's (participant, session) are rejected whole.
2. The cheap first pass, before anything is written: read every participant's details and find, per
   session, whether it keeps at least one episode (the same checks as the full pass, stopping at the first
   trial that passes); make the quasi-identifiers k-anonymous over the participants that keep one.
3. Process the sessions (a pure function each) on the chosen executor; identical results for any
   number of workers. Workers write their episodes (atomically).
4. Remove earlier runs' leftover episodes, write the report, then the manifest (``writer``). The output
   lock is held from the first write to the last.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

from tqdm import tqdm

from stages.common.io.atomic import remove_stale_temporaries
from stages.common.io.lock import output_lock
from stages.common.runner.executor import ExecutorSpec, map_ordered
from stages.ingest import append
from stages.ingest.anonymise import load_key, pseudonym
from stages.ingest.config import IngestConfig
from stages.ingest.discover import SessionRef, discover_sessions
from stages.ingest.errors import NothingIngestedError
from stages.ingest.kanon import Anonymity, QuasiIdentifiers, k_anonymise, normalise_details
from stages.ingest.parse import MAX_FILE_BYTES, parse_settings
from stages.ingest.report import IngestResult, build_manifest, build_report
from stages.ingest.session import NO_QUASI_IDENTIFIERS, SessionJob, SessionOutcome
from stages.ingest.truth import TrialTruth, TruthKey, load_truth
from stages.ingest.worker import run_session_job, screen_session_job
from stages.ingest.writer import begin_dataset, finish_dataset, refuse_linked_folders, remove_stale_episodes

__all__ = ["run"]


def _details(jobs: list[SessionJob]) -> dict[str, QuasiIdentifiers]:
    """Each participant's quasi-identifiers from the first of their sessions that has details."""
    found: dict[str, QuasiIdentifiers] = {}
    for job in jobs:
        path = job.ref.folder / "participant_details.json"
        if job.participant in found or path.is_symlink() or not path.is_file():
            continue
        if path.stat().st_size > MAX_FILE_BYTES:
            continue
        try:
            found[job.participant] = normalise_details(parse_settings(path.read_bytes()))
        except OSError:
            continue
    return found


def _jobs(
    refs: list[SessionRef],
    config: IngestConfig,
    names: dict[str, str],
    truth: dict[TruthKey, TrialTruth],
) -> list[SessionJob]:
    """One job per session, without quasi-identifiers yet."""
    jobs = []
    for ref in refs:
        own = {
            t: g for (e, p, s, t), g in truth.items() if (e, p, s) == (ref.experiment, ref.ppid, ref.session)
        }
        jobs.append(
            SessionJob(
                ref=ref,
                raw=config.raw,
                participant=names[ref.ppid],
                quasi_identifiers=NO_QUASI_IDENTIFIERS,
                truth=own,
                goal_tolerance_m=config.goal_tolerance_m,
                out=config.out,
            )
        )
    return jobs


def _keeping(jobs: list[SessionJob]) -> set[str]:
    """The participants with at least one session that keeps an episode (the first pass, in this process:
    it reads one movement file of a typical session)."""
    kept: set[str] = set()
    for job in jobs:
        if job.participant not in kept and screen_session_job(job):
            kept.add(job.participant)
    return kept


def _process(jobs: list[SessionJob], config: IngestConfig) -> list[SessionOutcome]:
    """Every session on the executor; the bar counts finished sessions, in whatever order they finish."""
    # this process takes sessions too: pool processes still importing never make a run slower than one
    spec = ExecutorSpec(kind=config.executor, workers=config.workers, parent_works=True)
    with tqdm(
        total=len(jobs), unit="session", desc="ingest", disable=not config.progress, leave=False
    ) as bar:
        return map_ordered(run_session_job, jobs, spec, progress=bar.update, describe=lambda job: job.label)


def _split_duplicates(
    refs: list[SessionRef], names: dict[str, str]
) -> tuple[list[SessionRef], list[SessionOutcome]]:
    """Sessions whose (participant, session) another folder already has are rejected whole."""
    seen: set[tuple[str, int | None]] = set()
    unique, duplicates = [], []
    for ref in refs:
        who = names[ref.ppid]
        if ref.session is None or (who, ref.session) not in seen:
            seen.add((who, ref.session))
            unique.append(ref)
            continue
        reason = "same participant and session as another folder (kept the first)"
        duplicates.append(SessionOutcome.rejected_whole(who, ref.session, len(ref.movement_files), reason))
    return unique, duplicates


def _ingest(
    config: IngestConfig, names: dict[str, str], refs: list[SessionRef]
) -> tuple[list[SessionOutcome], Anonymity]:
    """Decide k-anonymity in the first pass, then process (and write) every session once."""
    jobs = _jobs(refs, config, names, load_truth(config.truth))
    details = _details(jobs)
    kept = _keeping(jobs)
    anonymity = k_anonymise({p: q for p, q in details.items() if p in kept}, config.k, config.age_band_years)
    jobs = [
        replace(job, quasi_identifiers=anonymity.by_participant.get(job.participant, NO_QUASI_IDENTIFIERS))
        for job in jobs
    ]
    return _process(jobs, config), anonymity


def _result(
    out: Path, outcomes: list[SessionOutcome], report: dict[str, Any], manifest: dict[str, Any], stale: int
) -> IngestResult:
    counts = manifest["counts"]
    return IngestResult(
        dataset=out,
        episodes=sum(len(o.episodes) for o in outcomes),
        rejected=counts["rejected"],
        sessions=len(outcomes),
        participants=counts["participants"],
        source_rows=counts["source_rows"],
        kept_rows=counts["kept_rows"],
        rejected_by_reason=report["rejected_by_reason"],
        goal_resolution=report["goal_resolution"],
        stale_removed=stale,
    )


def run(config: IngestConfig) -> IngestResult:
    """Ingest ``config.raw`` into ``config.out`` (see the module docstring)."""
    key = load_key(config.key, new_key=config.new_key, out=config.out)
    refs = discover_sessions(config.raw)
    names = {ppid: pseudonym(key, ppid) for ppid in sorted({r.ppid for r in refs})}
    refs, duplicates = _split_duplicates(refs, names)
    out = Path(config.out)
    with output_lock(out):
        earlier = None
        if config.add:  # keep every earlier file; process only the sessions the dataset lacks
            earlier = append.check_key(out, key, config.key)
            refs, held = append.new_sessions(refs, names, earlier)
            if not refs:
                msg = (
                    f"RAW {config.raw}: nothing to add, the dataset already holds all {held} of its sessions"
                )
                raise NothingIngestedError(msg)
            refuse_linked_folders(out)
            swept = remove_stale_temporaries(out)
        else:
            swept = begin_dataset(out)
        outcomes, anonymity = _ingest(config, names, refs)
        outcomes += duplicates
        episodes = [e for o in outcomes for e in o.episodes]
        if not episodes:
            reasons = sorted({r["reason"] for o in outcomes for r in o.rejected})
            why = "; ".join(reasons)[:300]
            msg = f"RAW {config.raw}: no episode written, every movement file was rejected ({why})"
            raise NothingIngestedError(msg)
        removed = 0 if config.add else remove_stale_episodes(out, episodes)
        report = build_report(outcomes)
        manifest = build_manifest(
            outcomes,
            anonymity,
            k=config.k,
            age_band_years=config.age_band_years,
            ground_truth=any(e.meta["true_goal"] is not None for e in episodes),
        )
        manifest["anonymisation"]["key_check"] = append.key_check(key)
        if earlier is None:
            finish_dataset(out, report, manifest)
        else:
            manifest = append.merge_manifest(earlier, manifest)
            append.finish_added(out, report, manifest)
    return _result(out, outcomes, report, manifest, swept + removed)
