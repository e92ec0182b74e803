"""Writing the dataset folder: episodes, report, manifest, each atomically, under the output lock.

Order makes an interrupted run obvious and harmless: the old ``manifest.json`` is removed first and stale
temporaries are swept; the workers write the episodes (atomically, one by one, skipping files that already
hold the same bytes); then episodes of earlier runs that this run did not produce are removed, the report
is written, and the manifest last.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from schemas.errors import InputError
from stages.common.io.atomic import atomic_write_bytes, canonical_json, remove_stale_temporaries
from stages.common.io.episode_io import MANIFEST_NAME, write_manifest
from stages.common.io.hashing import sha256_bytes
from stages.ingest.report import REPORT_PATH
from stages.ingest.session import EpisodeOut

__all__ = ["begin_dataset", "finish_dataset", "refuse_linked_folders", "remove_stale_episodes"]

_EPISODE_FILE = re.compile(r"p-[0-9a-f]{12}_S[0-9]{3}_T[0-9]{3}\.mcap")


def _cannot_change(out: Path, err: OSError) -> InputError:
    msg = f"{out}: cannot change the output folder ({err.strerror or err}); make it writable, then rerun"
    return InputError(msg)


def refuse_linked_folders(out: Path) -> None:
    """Refuse ``episodes/`` or ``reports/`` that are symlinks: writes (and sweeps) would land elsewhere."""
    for name in ("episodes", "reports"):
        if (out / name).is_symlink():
            msg = f"{out / name}: is a symlink; the dataset folder must hold its own {name}/, remove the link"
            raise InputError(msg)


def begin_dataset(out: Path) -> int:
    """Remove the manifest and stale temporaries; return how many temporaries were swept."""
    refuse_linked_folders(out)
    try:
        (out / MANIFEST_NAME).unlink(missing_ok=True)
        (out / "episodes").mkdir(parents=True, exist_ok=True)
        return remove_stale_temporaries(out)
    except OSError as err:
        raise _cannot_change(out, err) from err


def remove_stale_episodes(out: Path, episodes: Sequence[EpisodeOut]) -> int:
    """Remove episode files of earlier runs that this run did not produce; return how many."""
    wanted = {f"{e.episode_id}.mcap" for e in episodes}
    removed = 0
    for path in sorted((out / "episodes").iterdir()):
        if _EPISODE_FILE.fullmatch(path.name) and path.name not in wanted:
            try:
                path.unlink()
            except OSError as err:
                raise _cannot_change(out, err) from err
            removed += 1
    return removed


def finish_dataset(out: Path, report: dict[str, Any], manifest_without_report: dict[str, Any]) -> None:
    """Write the report, then the manifest (holding the report's SHA-256)."""
    text = canonical_json(report).encode("utf-8")
    atomic_write_bytes(out / REPORT_PATH, text)
    manifest = {**manifest_without_report, "reports": [{"path": REPORT_PATH, "sha256": sha256_bytes(text)}]}
    write_manifest(out, manifest)
