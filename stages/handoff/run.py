"""``run(config) -> HandoffResult``: bundle a dataset for another lab.

The bundle is built in a staging folder beside ``config.out`` (``.tmp-<name>-staging``, locked while in
use) and moved into place only when complete and self-verified, so ``out`` is always either the previous
bundle or the new one. An existing ``out`` is replaced only if it is a bundle (it has
``manifest-sha256.txt``) or empty; anything else is refused. Layout of a bundle::

    README.md  index.html  LICENSE.md  bundle.json  manifest.json  manifest-sha256.txt
    episodes/*.mcap  reports/*  schemas/json/*.json  schemas/msg/*.msg  foxglove/layout.json
    figures/paths.png
    rosbag2/<episode_id>/{metadata.yaml, <episode_id>.mcap}  ros2/miracle_msgs/...   (--format rosbag2)
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

from tqdm import tqdm

from stages.common.io.atomic import atomic_write_json, atomic_write_text
from stages.common.io.bagit import CHECKSUMS, check_checksums, write_checksums
from stages.common.io.dataset import ReaderError, read_episode_meta
from stages.common.io.episode_io import read_manifest
from stages.common.io.lock import output_lock
from stages.common.runner.executor import ExecutorSpec, map_ordered
from stages.handoff.bundle import copy_dataset_files, write_ros_package, write_schemas
from stages.handoff.card import BundleFacts, render_card
from stages.handoff.card_facts import card_facts
from stages.handoff.card_html import card_html
from stages.handoff.config import HandoffConfig
from stages.handoff.errors import BundleError, HandoffInputError
from stages.handoff.figures import write_paths_figure
from stages.handoff.foxglove_layout import layout
from stages.handoff.licence import licence_text
from stages.handoff.rosbag2 import write_bag
from stages.handoff.rosmsgs import ROS_DISTRO

__all__ = ["BUNDLE_FORMAT", "HandoffResult", "run"]

BUNDLE_FORMAT = 1


@dataclass(frozen=True)
class HandoffResult:
    """Where the bundle is and what it holds."""

    bundle: Path
    episodes: int
    bags: int
    files: int
    formats: tuple[str, ...]


def _version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return "unknown"


def _bundle_record(config: HandoffConfig, manifest: dict[str, Any], bags: int) -> dict[str, Any]:
    """``bundle.json``: how the bundle was made. No path, host or time (it must be safe to publish)."""
    return {
        "bundle_format": BUNDLE_FORMAT,
        "dataset_format_version": manifest["format_version"],
        "dataset_tool_version": manifest["tool_version"],
        "handoff_tool_version": _version("miracle-nav"),
        "formats": list(config.formats),
        "licence": config.licence,
        "episodes": len(manifest["episodes"]),
        "rosbag2": {"bags": bags, "storage": "mcap", "ros_distro": ROS_DISTRO} if bags else None,
        "card": {"title": config.title, "maintainer": config.maintainer, "contact": config.contact,
                 "origin": config.origin, "ethics": config.ethics, "funding": config.funding},
        "versions": {name: _version(name) for name in ("mcap", "rosbags")},
    }  # fmt: skip


def _metas(target: Path, entries: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The ``episode`` record of every copied (hash-checked) episode, in manifest order."""
    try:
        return [read_episode_meta(target / e["path"]) for e in entries]
    except ReaderError as err:
        raise HandoffInputError(str(err)) from err


def _bag_job(job: tuple[Path, Path, int | str | None]) -> int:
    """One bag (a module-level function, so a process pool can run it); returns its message count."""
    return sum(write_bag(*job).messages.values())


def _build(config: HandoffConfig, manifest: dict[str, Any], target: Path) -> HandoffResult:
    entries = manifest["episodes"]
    bar = tqdm(entries, desc="handoff: episodes", unit="ep", disable=not config.progress)
    episode_bytes = copy_dataset_files(config.dataset, target, manifest, bar)
    write_schemas(target)
    atomic_write_text(target / "LICENSE.md", licence_text(config.licence, config.title, config.maintainer))
    metas = _metas(target, entries)
    extent = max((max(m["room_size"][0], m["room_size"][2]) for m in metas), default=10.0)
    atomic_write_json(target / "foxglove" / "layout.json", layout(extent))
    figure = write_paths_figure(target, manifest, metas)
    bags = 0
    if "rosbag2" in config.formats:
        (target / "rosbag2").mkdir()
        jobs = [(target / e["path"], target / "rosbag2" / Path(e["path"]).stem, e["tier"]) for e in entries]
        spec = ExecutorSpec(kind="local", workers=config.workers)
        with tqdm(total=len(jobs), desc="handoff: rosbag2", unit="bag", disable=not config.progress) as bar:
            bags = len(map_ordered(_bag_job, jobs, spec, progress=bar.update, describe=lambda j: j[1].name))
        write_ros_package(target, _version("miracle-nav"), config.maintainer)
    facts = card_facts(manifest, metas)
    card = render_card(facts, config, BundleFacts(episode_bytes, bags, ROS_DISTRO, figure))
    atomic_write_text(target / "README.md", card)
    atomic_write_text(target / "index.html", card_html(card, config.title))
    atomic_write_json(target / "bundle.json", _bundle_record(config, manifest, bags))
    files = len(write_checksums(target))
    findings = check_checksums(target)
    if findings:  # pragma: no cover - would mean the file system changed the bundle under us
        raise BundleError(findings[0])
    return HandoffResult(config.out, len(entries), bags, files, config.formats)


def _check_replaceable(out: Path) -> None:
    """Refuse an ``out`` that exists and is neither empty nor a bundle (never delete a user's files)."""
    if out.exists() and (not out.is_dir() or (any(out.iterdir()) and not (out / CHECKSUMS).is_file())):
        msg = f"{out}: exists and is not a bundle (no {CHECKSUMS}); choose another --out or remove it"
        raise HandoffInputError(msg)


def _replace(old: Path, new: Path, trash: Path) -> None:
    if old.exists():
        _check_replaceable(old)  # again: it may have changed while the bundle was built
        old.rename(trash)
    new.rename(old)
    shutil.rmtree(trash, ignore_errors=True)


def run(config: HandoffConfig) -> HandoffResult:
    """Write the bundle of ``config.dataset`` to ``config.out`` (see the module docstring)."""
    manifest = read_manifest(config.dataset)
    out = config.out
    _check_replaceable(out)
    staging = out.parent / f".tmp-{out.name}-staging"
    with output_lock(staging):
        target, trash = staging / "bundle", staging / "previous"
        for leftover in (target, trash):
            shutil.rmtree(leftover, ignore_errors=True)
        target.mkdir()
        result = _build(config, manifest, target)
        _replace(out, target, trash)
    shutil.rmtree(staging, ignore_errors=True)
    return result
