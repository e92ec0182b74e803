"""Fill a bundle folder: the dataset's files (hash-checked while copied), the schemas, the ROS 2 package.

Only what ``manifest.json`` lists is copied (the manifest itself, its episodes and reports), each file's
SHA-256 checked against the manifest on the way, so a damaged dataset never becomes a bundle and nothing
the manifest does not vouch for (run records, locks, stray files) leaves the study.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import schemas
from stages.common.io.atomic import atomic_write_bytes, atomic_write_text
from stages.common.io.episode_io import MANIFEST_NAME
from stages.common.io.hashing import sha256_bytes
from stages.handoff.errors import HandoffInputError
from stages.handoff.rosmsgs import ament_package_files, msg_definitions

__all__ = ["MAX_FILE_BYTES", "copy_checked", "copy_dataset_files", "write_ros_package", "write_schemas"]

#: The largest file a dataset may hold (the episode reader refuses larger ones too).
MAX_FILE_BYTES = 2 * 2**30


def copy_checked(source: Path, target: Path, sha256: str) -> int:
    """Copy ``source`` to ``target`` atomically if its SHA-256 is ``sha256``; return its size in bytes."""
    try:
        size = Path(source).stat().st_size
        if size > MAX_FILE_BYTES:  # checked before reading: a (sparse) giant would exhaust memory
            msg = f"{source}: {size >> 20} MiB, larger than any dataset file ({MAX_FILE_BYTES >> 20} MiB); "
            raise HandoffInputError(msg + "run `miracle verify` on the dataset")
        data = Path(source).read_bytes()
    except FileNotFoundError as err:
        msg = f"{source}: listed in {MANIFEST_NAME} but missing; re-run `miracle ingest` on the dataset"
        raise HandoffInputError(msg) from err
    actual = sha256_bytes(data)
    if actual != sha256:
        msg = (
            f"{source}: SHA-256 {actual[:12]}... differs from {MANIFEST_NAME} ({sha256[:12]}...); "
            "the dataset changed since ingest, run `miracle verify` on it and re-ingest"
        )
        raise HandoffInputError(msg)
    atomic_write_bytes(Path(target), data)
    return len(data)


def copy_dataset_files(
    dataset: Path, bundle: Path, manifest: dict[str, Any], entries: Iterable[dict[str, Any]]
) -> int:
    """Copy ``manifest.json`` (byte for byte) and the reports; ``entries`` (episodes) are copied as
    iterated, so the caller can wrap them in a progress bar. Return the episodes' total size in bytes."""
    atomic_write_bytes(bundle / MANIFEST_NAME, (Path(dataset) / MANIFEST_NAME).read_bytes())
    for report in manifest.get("reports", []):
        copy_checked(dataset / report["path"], bundle / report["path"], report["sha256"])
    return sum(copy_checked(dataset / e["path"], bundle / e["path"], e["sha256"]) for e in entries)


def write_schemas(bundle: Path) -> None:
    """Every JSON Schema (``schemas/json``) and ROS message definition (``schemas/msg``) of this version."""
    for name in schemas.available():
        atomic_write_bytes(bundle / "schemas" / "json" / f"{name}.json", schemas.schema_bytes(name))
    for name, text in msg_definitions().items():
        atomic_write_text(bundle / "schemas" / "msg" / f"{name}.msg", text)


def write_ros_package(bundle: Path, version: str, maintainer: str) -> None:
    """The buildable ament package ``ros2/miracle_msgs`` (for ``colcon build`` in a ROS 2 workspace)."""
    for rel, text in ament_package_files(version, maintainer).items():
        atomic_write_text(bundle / "ros2" / "miracle_msgs" / rel, text)
