"""Verify a dataset folder or a bundle with the reader alone: ``python -m miracle_reader verify FOLDER``.

For a lab that does not install the MIRACLE pipeline (only ``mcap``, ``numpy`` and ``pandas``). Every
finding is one line ``<file>: <problem>``. :func:`verify` checks:

- fixity: a bundle's every file against ``manifest-sha256.txt`` (missing, extra, changed;
  :func:`miracle_reader.fixity.check_checksums`), a dataset's episodes against ``manifest.json``;
- every report ``manifest.json`` lists: present, its SHA-256 the manifest's (:func:`report_findings`);
- every episode: present, its SHA-256 the manifest's, its MCAP records and CRCs sound, its channels,
  timing and every field the reader decodes (:func:`miracle_reader.episode.decode_episode`), and its
  metadata agreeing with its manifest entry (:func:`entry_findings`); no file in ``episodes/`` unlisted;
- a bundle's ``croissant.json`` lists exactly the manifest's episode files, with their SHA-256.

``miracle verify`` (the pipeline) runs the same fixity, report, entry and Croissant checks (this code), and on
top validates every message against its JSON Schema and scans all text for personal data.
A folder that is neither a dataset nor a bundle is refused at once (:func:`folder_kind`).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any, Protocol

from miracle_reader.errors import ReaderError
from miracle_reader.fixity import CHECKSUMS, check_checksums, listed_files, read_checksums, sha256_file

__all__ = [
    "BUNDLE",
    "CROISSANT",
    "DATASET",
    "MANIFEST",
    "Progress",
    "Verification",
    "croissant_findings",
    "entry_findings",
    "folder_kind",
    "no_progress",
    "report_findings",
    "unlisted_episodes",
    "verify",
]

BUNDLE, DATASET = "bundle", "dataset"
MANIFEST = "manifest.json"
CROISSANT = "croissant.json"
EPISODES = "episodes/"


class Progress(Protocol):
    """A progress bar factory: ``with progress(desc, total, unit) as advance: advance(n)``."""

    def __call__(self, desc: str, total: int, unit: str) -> AbstractContextManager[Callable[[int], None]]:
        """Open a bar of ``total`` ``unit`` s; the context value advances it."""


@contextmanager
def no_progress(desc: str, total: int, unit: str) -> Iterator[Callable[[int], None]]:
    """The :class:`Progress` that shows nothing."""
    del desc, total, unit
    yield _ignore


def _ignore(n: int) -> None:
    del n


@dataclass(frozen=True)
class Verification:
    """What was checked and what was found (``ok`` when nothing)."""

    folder: Path
    kind: str
    files_checked: int
    episodes_checked: int
    frames_checked: int
    findings: tuple[str, ...]

    @property
    def ok(self) -> bool:
        """True when there is no finding."""
        return not self.findings


def folder_kind(folder: Path) -> str:
    """:data:`BUNDLE` (has ``manifest-sha256.txt``) or :data:`DATASET` (has ``manifest.json``); any other
    folder raises :class:`ReaderError` in one line, before a file below it is read."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ReaderError(f"{folder}: not a folder; pass a dataset or bundle folder")
    if (folder / CHECKSUMS).is_file():
        return BUNDLE
    if (folder / MANIFEST).is_file():
        return DATASET
    msg = (
        f"{folder}: neither a dataset nor a bundle (no {MANIFEST}, no {CHECKSUMS}); pass the folder "
        "`miracle ingest --out` or `miracle handoff --out` wrote"
    )
    raise ReaderError(msg)


#: manifest entry field -> how to read it from the episode's metadata record
_ENTRY_FIELDS: dict[str, Callable[[dict[str, Any]], Any]] = {
    "participant": lambda m: m["participant"],
    "session": lambda m: m["session"],
    "trial": lambda m: m["trial"],
    "block": lambda m: m["block"],
    "block_name": lambda m: m["block_name"],
    "rows": lambda m: m["rows"]["kept"],
    "source_rows": lambda m: m["rows"]["source"],
    "duration_s": lambda m: m["duration_s"],
}


def entry_findings(
    rel: str, meta: dict[str, Any], entry: dict[str, Any], messages: int | None = None
) -> list[str]:
    """Where the episode's metadata ``meta`` (and its message count, when given) disagree with its
    ``manifest.json`` entry, one line each; also a file name that is not its ``episode_id``."""
    try:
        expected = {key: read(meta) for key, read in _ENTRY_FIELDS.items()}
    except (KeyError, TypeError) as err:
        return [f"{rel}: the episode record lacks {err}; the file is damaged"]
    if messages is not None:
        expected["messages"] = messages
    found = [
        f"{rel}: manifest says {k}={entry.get(k)!r}, the episode has {v!r}"
        for k, v in expected.items()
        if entry.get(k) != v
    ]
    if PurePosixPath(rel).stem != meta.get("episode_id"):
        found.append(f"{rel}: file name differs from its episode_id")
    return found


def report_findings(folder: Path, reports: list[dict[str, Any]]) -> list[str]:
    """A finding for every report ``manifest.json`` lists that is missing or whose SHA-256 differs."""
    findings = []
    for report in reports:
        path = Path(folder) / report["path"]
        if not path.is_file():
            findings.append(f"{report['path']}: listed in the manifest but missing")
        elif sha256_file(path) != report["sha256"]:
            findings.append(f"{report['path']}: SHA-256 differs from the manifest")
    return findings


def unlisted_episodes(folder: Path, listed: set[str]) -> list[str]:
    """A finding for every file in ``episodes/`` that ``manifest.json`` does not list."""
    return [
        f"{rel}: in episodes/ but not listed in the manifest"
        for rel in listed_files(folder)
        if rel.startswith(EPISODES) and rel not in listed
    ]


def _croissant_files(folder: Path) -> dict[str, str | None]:
    """``{contentUrl: sha256}`` of the ``cr:FileObject`` entries of ``croissant.json``."""
    path = folder / CROISSANT
    try:
        record = json.loads(path.read_bytes())
        distribution = record["distribution"]
        return {
            str(item["contentUrl"]): item.get("sha256")
            for item in distribution
            if item.get("@type") == "cr:FileObject"
        }
    except FileNotFoundError as err:
        raise ReaderError(f"{path}: missing; rebuild the bundle with miracle handoff") from err
    except (OSError, ValueError, RecursionError, KeyError, TypeError, AttributeError) as err:
        msg = f"{path}: not a Croissant record with a distribution ({type(err).__name__}); rebuild the bundle"
        raise ReaderError(msg) from err


def croissant_findings(folder: Path, episodes: dict[str, str]) -> list[str]:
    """Where a bundle's ``croissant.json`` does not list exactly the episode files ``episodes``
    (``{path: sha256}`` from ``manifest.json``), with their SHA-256."""
    path = Path(folder) / CROISSANT
    try:
        listed = {rel: sha for rel, sha in _croissant_files(Path(folder)).items() if rel.startswith(EPISODES)}
    except ReaderError as err:
        return [str(err)]
    findings = [
        f"{path}: does not list episode {rel}; rebuild the bundle"
        for rel in sorted(set(episodes) - set(listed))
    ]
    findings += [
        f"{path}: lists {rel}, which manifest.json does not; rebuild the bundle"
        for rel in sorted(set(listed) - set(episodes))
    ]
    findings += [
        f"{path}: the SHA-256 of {rel} differs from manifest.json's; rebuild the bundle"
        for rel in sorted(set(listed) & set(episodes))
        if listed[rel] != episodes[rel]
    ]
    return findings


def _read_manifest(folder: Path) -> dict[str, Any]:
    from miracle_reader.dataset import MiracleDataset  # noqa: PLC0415 (numpy and pandas only when verifying)

    MiracleDataset(folder)  # the format version and every entry's fields, as the reader needs them
    manifest: dict[str, Any] = json.loads((folder / MANIFEST).read_bytes())
    return manifest


def _episode_findings(folder: Path, entry: dict[str, Any]) -> tuple[list[str], int]:
    """Fixity, the MCAP check and the manifest agreement of one episode; ``(findings, frames)``."""
    from miracle_reader.episode import decode_episode  # noqa: PLC0415 (numpy only when verifying)

    rel = entry["path"]
    path = folder / rel
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return [f"{rel}: listed in the manifest but missing"], 0
    findings = []
    if hashlib.sha256(data).hexdigest() != entry["sha256"]:
        findings.append(f"{rel}: SHA-256 differs from the manifest (file changed or damaged)")
    try:
        episode = decode_episode(data, path)
    except ReaderError as err:
        return [*findings, f"{rel}: {err}"], 0
    return findings + entry_findings(rel, episode.meta, entry), len(episode.t)


def verify(folder: Path, *, progress: Progress = no_progress) -> Verification:
    """Every check of the module docstring on the dataset or bundle ``folder``."""
    folder = Path(folder)
    kind = folder_kind(folder)
    files = 0
    if kind == BUNDLE:
        try:
            files = len(read_checksums(folder)) + 1
            with progress("verify: fixity", files - 1, "file") as advance:
                fixity = check_checksums(folder, progress=advance)
        except ReaderError as err:
            return Verification(folder, kind, 0, 0, 0, (str(err),))
        if fixity:  # a changed file makes every later check noise
            return Verification(folder, kind, files, 0, 0, tuple(fixity))
    try:
        manifest = _read_manifest(folder)
    except (ReaderError, OSError, ValueError) as err:
        return Verification(folder, kind, files, 0, 0, (str(err),))
    entries = manifest["episodes"]
    findings: list[str] = []
    frames = 0
    with progress("verify: episodes", len(entries), "ep") as advance:
        for entry in entries:
            found, n = _episode_findings(folder, entry)
            findings += found
            frames += n
            advance(1)
    findings += report_findings(folder, manifest.get("reports", []))
    findings += unlisted_episodes(folder, {e["path"] for e in entries})
    if kind == BUNDLE:
        findings += croissant_findings(folder, {e["path"]: e["sha256"] for e in entries})
    else:
        files = len(entries) + len(manifest.get("reports", [])) + 1
    return Verification(folder, kind, files, len(entries), frames, tuple(findings))
