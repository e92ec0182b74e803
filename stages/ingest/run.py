"""``run(IngestConfig) -> IngestResult``: raw DeFINE study folder -> anonymised MCAP dataset.

1. Load (or, with ``--new-key``, create) the pseudonym key; discover the sessions; load the ground truth.
2. Read every participant's details and make the quasi-identifiers k-anonymous.
3. Process the sessions (a pure function each) on the chosen executor; identical results for any
   number of workers. Quasi-identifiers are recomputed over the participants that kept an episode, and
   the few sessions whose values change are processed again.
   Workers write their episodes (atomically); sessions repeating another folder's (participant, session)
   are rejected whole.
4. Remove earlier runs' leftover episodes, write the report, then the manifest (``writer``). The output
   lock is held from the first write to the last.
"""

from __future__ import annotations

from pathlib import Path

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
from stages.ingest.session import SessionJob, SessionOutcome, run_session_job
from stages.ingest.truth import TruthKey, load_truth
from stages.ingest.writer import begin_dataset, finish_dataset, refuse_linked_folders, remove_stale_episodes

__all__ = ["run"]


def _details(refs: list[SessionRef], key: bytes) -> dict[str, QuasiIdentifiers]:
    """Each participant's quasi-identifiers from the first of their sessions that has details."""
    found: dict[str, QuasiIdentifiers] = {}
    for ref in refs:
        who = pseudonym(key, ref.ppid)
        path = ref.folder / "participant_details.json"
        if who in found or path.is_symlink() or not path.is_file() or path.stat().st_size > MAX_FILE_BYTES:
            continue
        try:
            found[who] = normalise_details(parse_settings(path.read_bytes()))
        except OSError:
            continue
    return found


def _jobs(
    refs: list[SessionRef],
    config: IngestConfig,
    key: bytes,
    anonymity: Anonymity,
    truth: dict[TruthKey, tuple[float, float]],
) -> list[SessionJob]:
    empty: dict[str, str | None] = {"age_band": None, "gender": None, "degree": None}
    jobs = []
    for ref in refs:
        who = pseudonym(key, ref.ppid)
        own = {
            t: g for (e, p, s, t), g in truth.items() if (e, p, s) == (ref.experiment, ref.ppid, ref.session)
        }
        jobs.append(
            SessionJob(
                ref=ref,
                raw=config.raw,
                key=key,
                quasi_identifiers=anonymity.by_participant.get(who, empty),
                truth=own,
                goal_tolerance_m=config.goal_tolerance_m,
                out=config.out,
            )
        )
    return jobs


def _process(jobs: list[SessionJob], config: IngestConfig, total_files: int) -> list[SessionOutcome]:
    spec = ExecutorSpec(kind=config.executor, workers=config.workers)
    with tqdm(total=total_files, unit="file", desc="ingest", disable=not config.progress, leave=False) as bar:
        done = iter(jobs)
        return map_ordered(
            run_session_job,
            jobs,
            spec,
            progress=lambda _n: bar.update(len(next(done).ref.movement_files)),
            describe=lambda job: f"session {jobs.index(job) + 1} of {len(jobs)}",
        )


def _split_duplicates(refs: list[SessionRef], key: bytes) -> tuple[list[SessionRef], list[SessionOutcome]]:
    """Sessions whose (participant, session) another folder already has are rejected whole."""
    seen: set[tuple[str, int | None]] = set()
    unique, duplicates = [], []
    for ref in refs:
        who = pseudonym(key, ref.ppid)
        if ref.session is None or (who, ref.session) not in seen:
            seen.add((who, ref.session))
            unique.append(ref)
            continue
        reason = "same participant and session as another folder (kept the first)"
        rejected = tuple(
            {"source": f"{who} S{ref.session:03d} file {n}", "reason": reason}
            for n in range(1, len(ref.movement_files) + 1)
        )
        report = {
            "participant": who,
            "session": ref.session,
            "complete": False,
            "marked_bad": False,
            "settings_keys": [],
            "movement_files": len(ref.movement_files),
            "episodes": 0,
            "rejected": len(rejected),
            "log_lines": {},
        }
        duplicates.append(SessionOutcome((), rejected, report))
    return unique, duplicates


def _ingest(
    config: IngestConfig, key: bytes, refs: list[SessionRef]
) -> tuple[list[SessionOutcome], Anonymity]:
    """Process (and write) every session; redo the few whose quasi-identifiers change (module docstring)."""
    truth = load_truth(config.truth)
    details = _details(refs, key)
    anonymity = k_anonymise(details, config.k, config.age_band_years)
    jobs = _jobs(refs, config, key, anonymity, truth)
    outcomes = _process(jobs, config, sum(len(r.movement_files) for r in refs))
    kept = {e.meta["participant"] for o in outcomes for e in o.episodes}
    final = k_anonymise({p: q for p, q in details.items() if p in kept}, config.k, config.age_band_years)
    changed = {p for p in kept if final.by_participant.get(p) != anonymity.by_participant.get(p)}
    if changed:
        redo = [i for i, o in enumerate(outcomes) if o.report["participant"] in changed]
        again = _process(_jobs([refs[i] for i in redo], config, key, final, truth), config, 0)
        for i, outcome in zip(redo, again, strict=True):
            outcomes[i] = outcome
    return outcomes, final


def run(config: IngestConfig) -> IngestResult:
    """Ingest ``config.raw`` into ``config.out`` (see the module docstring)."""
    key = load_key(config.key, new_key=config.new_key, out=config.out)
    refs, duplicates = _split_duplicates(discover_sessions(config.raw), key)
    out = Path(config.out)
    with output_lock(out):
        earlier = None
        if config.add:  # keep every earlier file; process only the sessions the dataset lacks
            earlier = append.check_key(out, key, config.key)
            refs, held = append.new_sessions(refs, key, earlier)
            if not refs:
                msg = (
                    f"RAW {config.raw}: nothing to add, the dataset already holds all {held} of its sessions"
                )
                raise NothingIngestedError(msg)
            refuse_linked_folders(out)
            swept = remove_stale_temporaries(out)
        else:
            swept = begin_dataset(out)
        outcomes, anonymity = _ingest(config, key, refs)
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
    return IngestResult(
        dataset=out,
        episodes=len(episodes),
        rejected=manifest["counts"]["rejected"],
        sessions=len(outcomes),
        participants=manifest["counts"]["participants"],
        source_rows=manifest["counts"]["source_rows"],
        kept_rows=manifest["counts"]["kept_rows"],
        rejected_by_reason=report["rejected_by_reason"],
        goal_resolution=report["goal_resolution"],
        stale_removed=swept + removed,
    )
