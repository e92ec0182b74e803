"""Sweep-local copies of DATASET, one per tiers setting: episodes hard-linked, manifest and reports copied.

Cutting tiers rewrites a dataset's ``manifest.json`` (``miracle tiers``), so each tiers setting of the
grid gets its own copy under ``SWEEP/datasets/tiers-<tag>/`` and DATASET itself is never written. Episode
files are hard links (no space, no copying time; a copy where the file system refuses links), which is
safe because no stage ever rewrites an episode in place: the tiers stage replaces only the manifest and
its reports, atomically. The copy is remade on every run, so it follows DATASET; re-tiering it gives
the same manifest bytes, so training runs resume from their checkpoints.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from stages.common.io.atomic import atomic_write_bytes
from stages.common.io.episode_io import MANIFEST_NAME, read_manifest
from stages.sweep.errors import SweepRunError

__all__ = ["link_dataset"]


def _link_or_copy(src: Path, dst: Path) -> None:
    dst.unlink(missing_ok=True)
    try:
        os.link(src, dst)
    except OSError:
        shutil.copyfile(src, dst)


def link_dataset(src: Path, dst: Path) -> Path:
    """Make ``dst`` a copy of dataset ``src`` (episodes linked; see the module docstring); return ``dst``."""
    src, dst = Path(src), Path(dst)
    manifest = read_manifest(src)
    wanted = {e["path"] for e in manifest["episodes"]} | {r["path"] for r in manifest.get("reports", [])}
    try:
        for rel in sorted(wanted):
            if not (src / rel).is_file():
                raise SweepRunError(
                    f"{src / rel}: listed in the manifest but missing; re-run `miracle ingest`"
                )
            target = dst / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            if rel.startswith("episodes/"):
                _link_or_copy(src / rel, target)
            else:
                atomic_write_bytes(target, (src / rel).read_bytes())
        for old in sorted(p for p in dst.rglob("*") if p.is_file()):
            rel = old.relative_to(dst).as_posix()
            if rel not in wanted and rel != MANIFEST_NAME and not old.name.startswith("."):
                old.unlink()
    except OSError as err:
        raise SweepRunError(
            f"{dst}: cannot lay out the tiered copy of {src} ({err.strerror or err})"
        ) from err
    atomic_write_bytes(dst / MANIFEST_NAME, (src / MANIFEST_NAME).read_bytes())
    return dst
