"""Writing the dataset folder: episodes, report, manifest, each atomically, under the output lock.

Order makes an interrupted run obvious and harmless: the old ``manifest.json`` is removed first, stale
temporaries are swept, episodes and the report are written (atomically, one by one), episodes of earlier
runs that this run did not produce are removed, and the manifest is written last.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from stages.common.atomic import atomic_write_bytes, canonical_json, remove_stale_temporaries
from stages.common.episode_io import MANIFEST_NAME, write_manifest
from stages.common.hashing import sha256_bytes
from stages.ingest.report import REPORT_PATH
from stages.ingest.session import EpisodeOut

__all__ = ["begin_dataset", "finish_dataset", "write_episodes"]

_EPISODE_FILE = re.compile(r"p-[0-9a-f]{12}_S[0-9]{3}_T[0-9]{3}\.mcap")


def begin_dataset(out: Path) -> int:
    """Remove the manifest and stale temporaries; return how many temporaries were swept."""
    (out / MANIFEST_NAME).unlink(missing_ok=True)
    (out / "episodes").mkdir(parents=True, exist_ok=True)
    return remove_stale_temporaries(out)


def write_episodes(out: Path, episodes: Sequence[EpisodeOut]) -> int:
    """Write the episodes; remove earlier runs' episode files not among them; return how many removed."""
    folder = out / "episodes"
    wanted = {f"{e.episode_id}.mcap" for e in episodes}
    for episode in episodes:
        atomic_write_bytes(folder / f"{episode.episode_id}.mcap", episode.blob)
    removed = 0
    for path in sorted(folder.iterdir()):
        if _EPISODE_FILE.fullmatch(path.name) and path.name not in wanted:
            path.unlink()
            removed += 1
    return removed


def finish_dataset(out: Path, report: dict[str, Any], manifest_without_report: dict[str, Any]) -> None:
    """Write the report, then the manifest (holding the report's SHA-256)."""
    text = canonical_json(report).encode("utf-8")
    atomic_write_bytes(out / REPORT_PATH, text)
    manifest = {**manifest_without_report, "reports": [{"path": REPORT_PATH, "sha256": sha256_bytes(text)}]}
    write_manifest(out, manifest)
