"""Verify a dataset folder: hashes, schemas, consistency with the manifest, and no personal data.

Every finding is one line ``<file>: <problem>``. Checks: the manifest parses and validates; every listed
episode and report exists and has its SHA-256; every episode decodes with all messages and its
``episode`` metadata valid (``stages.common.io.episode_io``) and agrees with its manifest entry; no file under
``episodes/`` is unlisted; every file name, the manifest, the report, every other JSON/text file and all
decoded MCAP text hold no date, absolute time, path, e-mail or DeFINE id (:mod:`stages.verify.scan`).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from miracle_reader.verify import Progress, entry_findings, no_progress, report_findings, unlisted_episodes

import schemas
from schemas.errors import MiracleError
from stages.common.io.episode_contents import collect_grouped
from stages.common.io.episode_io import (
    MANIFEST_NAME,
    episode_from_contents,
    episode_from_grouped,
    read_manifest,
    read_mcap,
)
from stages.common.io.hashing import sha256_file
from stages.common.io.lock import LOCK_NAME
from stages.common.runner.executor import ExecutorSpec, map_ordered
from stages.verify.scan import scan_exact_poses, scan_text_for_personal_data
from stages.verify.texts import grouped_texts, mcap_texts

__all__ = ["VerifyResult", "scan_file_names", "verify_dataset"]

_TEXT_SUFFIXES = {".json", ".txt", ".csv", ".md", ".html", ".yaml", ".yml"}
_MAX_TEXT_BYTES = 64 * 2**20


@dataclass(frozen=True)
class VerifyResult:
    """What was checked and what was found (``ok`` when nothing)."""

    folder: Path
    files_checked: int
    episodes_checked: int
    messages_checked: int
    findings: tuple[str, ...]

    @property
    def ok(self) -> bool:
        """True when there is no finding."""
        return not self.findings


def _scan(where: str, text: str) -> list[str]:
    return [f"{where}: possible personal data: {f}" for f in scan_text_for_personal_data(text)]


def scan_file_names(folder: Path) -> list[str]:
    """Findings in the relative path of every file and folder below ``folder``."""
    findings = []
    for path in sorted(Path(folder).rglob("*")):
        rel = path.relative_to(folder).as_posix()
        findings.extend(_scan(f"file name {rel!r}", rel))
    return findings


def _sound_episode(path: Path, entry: dict[str, Any]) -> int | None:
    """The message count of an episode that passes every check of :func:`_check_episode` (no finding),
    proven in one read of the file's bytes (hashed, then read by :func:`collect_grouped`, the messages
    grouped by channel once for the schema check, the decoder and the scan); None for any other episode
    (a check fails, or this path does not decide), which :func:`_check_episode` then checks in full and
    words. So this never changes a finding, only skips work on a sound episode."""
    rel = entry["path"]
    try:
        data = path.read_bytes()
        if hashlib.sha256(data).hexdigest() != entry["sha256"]:
            return None
        contents, grouped = collect_grouped(data)
        checked = episode_from_grouped(path, contents, grouped)
    except Exception:  # untrusted bytes: any failure is worded by the full check
        return None
    messages = sum(len(group) for group in grouped.values())
    if checked is None or entry_findings(rel, checked[0].meta, entry, messages):
        return None
    exact = checked[1]  # pose channels in the writer's exact form: only compact dates can match there
    datas = {cid: [payload for _, payload in group] for cid, group in grouped.items()}
    if any(scan_exact_poses(b"\n".join(datas.pop(cid))) for cid in exact if cid in datas):
        return None
    if any(scan_text_for_personal_data(text) for _, text in grouped_texts(contents, datas)):
        return None
    return messages


def _check_episode(job: tuple[Path, dict[str, Any]]) -> tuple[list[str], int]:
    """One episode's findings and message count (module level, so a process pool can run it)."""
    folder, entry = job
    rel = entry["path"]
    path = folder / rel
    if not path.is_file():
        return [f"{rel}: listed in the manifest but missing"], 0
    sound = _sound_episode(path, entry)
    if sound is not None:
        return [], sound
    findings = []
    if sha256_file(path) != entry["sha256"]:
        findings.append(f"{rel}: SHA-256 differs from the manifest (file changed or damaged)")
    try:
        contents = read_mcap(path)
        episode = episode_from_contents(path, contents)
    except MiracleError as err:
        return [*findings, f"{rel}: {err}"], 0
    findings.extend(entry_findings(rel, episode.meta, entry, len(contents.messages)))
    for where, text in mcap_texts(contents):
        findings.extend(_scan(f"{rel} {where}", text))
    return findings, len(contents.messages)


def _other_files(folder: Path, listed: set[str]) -> Iterator[Path]:
    for path in sorted(folder.rglob("*")):
        rel = path.relative_to(folder).as_posix()
        if path.is_file() and rel not in listed and rel not in {MANIFEST_NAME, LOCK_NAME}:
            yield path


def verify_dataset(folder: Path, *, progress: Progress = no_progress, workers: int = 1) -> VerifyResult:
    """Run every check on the dataset ``folder`` (see the module docstring); ``progress`` draws a bar
    over the episodes (:func:`stages.verify.progress.bars`), ``workers`` processes check them."""
    folder = Path(folder)
    findings = scan_file_names(folder)
    try:
        manifest = read_manifest(folder)
    except MiracleError as err:
        return VerifyResult(folder, 0, 0, 0, (*findings, str(err)))
    findings.extend(_scan(MANIFEST_NAME, (folder / MANIFEST_NAME).read_text("utf-8", errors="replace")))
    listed = {e["path"] for e in manifest["episodes"]} | {r["path"] for r in manifest["reports"]}
    jobs = [(folder, entry) for entry in manifest["episodes"]]
    spec = ExecutorSpec(kind="local", workers=workers)
    with progress("verify: episodes", len(jobs), "ep") as advance:
        checked = map_ordered(_check_episode, jobs, spec, progress=advance, describe=lambda j: j[1]["path"])
    messages = 0
    for found, n in checked:
        findings.extend(found)
        messages += n
    findings.extend(report_findings(folder, manifest["reports"]))
    findings.extend(_check_report(folder))
    findings.extend(unlisted_episodes(folder, listed))
    others = list(_other_files(folder, listed))
    for path in others:
        rel = path.relative_to(folder).as_posix()
        if rel.startswith("episodes/"):
            continue
        if path.suffix.lower() in _TEXT_SUFFIXES and path.stat().st_size <= _MAX_TEXT_BYTES:
            findings.extend(_scan(rel, path.read_text("utf-8", errors="replace")))
    files = len(manifest["episodes"]) + len(manifest["reports"]) + len(others) + 1
    return VerifyResult(folder, files, len(manifest["episodes"]), messages, tuple(findings))


def _check_report(folder: Path) -> list[str]:
    path = folder / "reports" / "ingest_report.json"
    if not path.is_file():
        return []
    text = path.read_text("utf-8", errors="replace")
    try:
        schemas.validate("miracle.ingest_report", json.loads(text), "reports/ingest_report.json")
    except (ValueError, RecursionError, MiracleError) as err:  # RecursionError: JSON nested too deep
        return [f"reports/ingest_report.json: {err}"]
    return _scan("reports/ingest_report.json", text)
