"""Adding sessions to an existing dataset: ``miracle ingest RAW --out DATASET --key KEY --add``.

Contract: with the study's key, every earlier pseudonym and episode file stays byte-identical. Sessions
of RAW that the dataset already holds (same pseudonym and session number) are not processed again; no
earlier file is rewritten or removed; the new episodes are appended and the manifest is refreshed (new
entries added, counts summed, rejections and the batch's report appended, the ``tiers`` section kept).
The manifest is replaced last and atomically, so an interrupted ``--add`` leaves the earlier dataset
intact (plus unlisted new files, which a rerun writes again byte for byte).

A different key is refused. Every manifest carries ``anonymisation.key_check``, the first 16 hex digits
of HMAC-SHA256(key, ``KEY_CHECK_INPUT``): a keyed MAC of a public constant, which tells no more about the
key than one more pseudonym would, and never the key itself.

The added participants' quasi-identifiers are made k-anonymous among the added batch (every group of
each batch has at least k members, so every group of the union has too); the batch's steps are recorded
in ``anonymisation.steps`` with the prefix ``added sessions:``.
"""

from __future__ import annotations

import hashlib
import hmac
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from schemas.errors import ArtifactError
from stages.common.io.atomic import atomic_write_bytes, canonical_json
from stages.common.io.episode_io import MANIFEST_NAME, read_manifest, write_manifest
from stages.common.io.hashing import sha256_bytes
from stages.ingest.discover import SessionRef
from stages.ingest.errors import KeyFileError, NothingIngestedError

__all__ = ["KEY_CHECK_INPUT", "check_key", "finish_added", "key_check", "merge_manifest", "new_sessions"]

KEY_CHECK_INPUT = b"miracle key check v1"
_SOURCE = re.compile(r"(p-[0-9a-f]{12}) S([0-9]{3})")


def key_check(key: bytes) -> str:
    """The key's check value (module docstring)."""
    return hmac.new(key, KEY_CHECK_INPUT, hashlib.sha256).hexdigest()[:16]


def check_key(out: Path, key: bytes, key_path: Path) -> dict[str, Any]:
    """The existing manifest of ``out``, if ``key`` is the key it was made with; else a clear error."""
    try:
        manifest = read_manifest(out)
    except ArtifactError as err:
        msg = f"--add: {out} holds no readable dataset to add to ({err}); run without --add to create it"
        raise NothingIngestedError(msg) from err
    stored = manifest["anonymisation"].get("key_check")
    if stored is None:
        msg = (
            f"--add: {out / MANIFEST_NAME} has no key check (written before --add existed); "
            "re-ingest all sessions without --add"
        )
        raise KeyFileError(msg)
    if not hmac.compare_digest(stored, key_check(key)):
        msg = (
            f"--key {key_path}: not the key {out} was made with (key check differs); use the study's "
            "key, or ingest into a new --out (new pseudonyms)"
        )
        raise KeyFileError(msg)
    return manifest


def new_sessions(
    refs: Sequence[SessionRef], names: dict[str, str], manifest: dict[str, Any]
) -> tuple[list[SessionRef], int]:
    """The sessions of ``refs`` the dataset does not hold yet, and how many it already holds (``names``:
    each ppid's pseudonym)."""
    held = {(e["participant"], e["session"]) for e in manifest["episodes"]}
    held |= {(m[1], int(m[2])) for r in manifest["rejected"] if (m := _SOURCE.match(r["source"]))}
    fresh = [r for r in refs if (names[r.ppid], r.session) not in held]
    return fresh, len(refs) - len(fresh)


def _report_path(manifest: dict[str, Any]) -> str:
    taken = {r["path"] for r in manifest["reports"]}
    n = len(taken) + 1
    while f"reports/ingest_report_{n}.json" in taken:
        n += 1
    return f"reports/ingest_report_{n}.json"


def merge_manifest(old: dict[str, Any], new: dict[str, Any]) -> dict[str, Any]:
    """``old`` with ``new``'s episodes and rejections appended (both without the added batch's report)."""
    episodes = sorted([*old["episodes"], *new["episodes"]], key=lambda e: e["path"])
    paths = [e["path"] for e in episodes]
    if len(set(paths)) != len(paths):
        msg = "--add: an added episode has the path of an earlier one; nothing was changed"
        raise ArtifactError(msg)
    counts = {k: old["counts"].get(k, 0) + new["counts"].get(k, 0) for k in {*old["counts"], *new["counts"]}}
    counts["participants"] = len({e["participant"] for e in episodes})
    a_old, a_new = old["anonymisation"], new["anonymisation"]
    anonymisation = {
        **a_old,
        "suppressed_participants": a_old["suppressed_participants"] + a_new["suppressed_participants"],
        "steps": [*a_old["steps"], *(f"added sessions: {s}"[:200] for s in a_new["steps"])],
    }
    return {
        **old,
        "tool_version": new["tool_version"],
        "anonymisation": anonymisation,
        "ground_truth": bool(old["ground_truth"] or new["ground_truth"]),
        "counts": dict(sorted(counts.items())),
        "episodes": episodes,
        "rejected": sorted([*old["rejected"], *new["rejected"]], key=lambda r: (r["source"], r["reason"])),
    }


def finish_added(out: Path, report: dict[str, Any], merged: dict[str, Any]) -> None:
    """Write the added batch's report beside the earlier ones, then the refreshed manifest (last)."""
    rel = _report_path(merged)
    text = canonical_json(report).encode("utf-8")
    atomic_write_bytes(out / rel, text)
    write_manifest(
        out, {**merged, "reports": [*merged["reports"], {"path": rel, "sha256": sha256_bytes(text)}]}
    )
