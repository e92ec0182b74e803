"""``run(config) -> HandoffResult``: bundle a dataset for another lab.

The bundle is built in a staging folder beside ``config.out`` (``.tmp-<name>-staging``, locked while in
use) and moved into place only when complete and self-verified, so ``out`` is always either the previous
bundle or the new one. An existing ``out`` is replaced only if it is a bundle (it has
``manifest-sha256.txt``) or empty; anything else is refused. Layout of a bundle::

    README.md  index.html  LICENSE.md  CITATION.cff  CHANGELOG.md  bundle.json  manifest.json
    splits.json  info.json  stats.json  manifest-sha256.txt
    croissant.json  episodes/*.mcap  reports/*  schemas/json/*.json  schemas/msg/*.msg  reader/
    foxglove/layout-mcap.json  figures/paths.png
    rosbag2/<episode_id>/{metadata.yaml, <episode_id>.mcap}  ros2/miracle_msgs/...   (--format rosbag2)
    foxglove/layout-rosbag2.json                                                   (--format rosbag2)
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import miracle_reader
from tqdm import tqdm

from stages.common.io.atomic import atomic_write_json, atomic_write_text
from stages.common.io.bagit import CHECKSUMS, check_checksums, write_checksums
from stages.common.io.dataset import ReaderError, open_dataset, read_episode_meta
from stages.common.io.episode_io import read_manifest
from stages.common.io.hashing import sha256_file
from stages.common.io.lock import output_lock
from stages.common.io.splits import DEFAULT_FOLDS, layout_of
from stages.common.io.splits_file import SPLITS_FILE, SPLITS_FORMAT_VERSION, splits_record
from stages.common.runner.executor import ExecutorSpec, map_ordered
from stages.handoff.bundle import copy_dataset_files, write_ros_package, write_schemas
from stages.handoff.card import BundleFacts, render_card
from stages.handoff.card_facts import card_facts
from stages.handoff.card_html import card_html
from stages.handoff.citation import changelog, citation_cff, dataset_version, ingest_batches
from stages.handoff.config import HandoffConfig
from stages.handoff.croissant import croissant_record
from stages.handoff.dataset_info import dataset_info, dataset_stats
from stages.handoff.errors import BundleError, HandoffInputError
from stages.handoff.figures import write_paths_figure
from stages.handoff.foxglove_layout import LAYOUT_FILES, layout
from stages.handoff.front_matter import TAGS, front_matter
from stages.handoff.licence import licence_text
from stages.handoff.reader_copy import copy_reader
from stages.handoff.rosbag2 import write_bag
from stages.handoff.rosmsgs import ROS_DISTRO

__all__ = ["BUNDLE_FORMAT", "HandoffResult", "run"]

BUNDLE_FORMAT = 2
SIMULATION_FORMAT = "miracle.simulate_marker/1"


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


def _bundle_record(
    config: HandoffConfig, manifest: dict[str, Any], bags: int, facts: BundleFacts
) -> dict[str, Any]:
    """``bundle.json``: how the bundle was made. No path, host or time (it must be safe to publish); card
    fields that were not given are left out rather than written empty."""
    card = {"title": config.title, "maintainer": config.maintainer, "contact": config.contact,
            "origin": config.origin, "ethics": config.ethics, "funding": config.funding}  # fmt: skip
    return {
        "bundle_format": BUNDLE_FORMAT,
        "dataset_version": facts.version,
        "dataset_format_version": manifest["format_version"],
        "dataset_tool_version": manifest["tool_version"],
        "handoff_tool_version": _version("miracle-nav"),
        "formats": list(config.formats),
        "licence": config.licence,
        "episodes": len(manifest["episodes"]),
        **({"rosbag2": {"bags": bags, "storage": "mcap", "ros_distro": ROS_DISTRO}} if bags else {}),
        **({"simulation": facts.simulation} if facts.simulation else {}),
        "card": {k: v for k, v in card.items() if v},
        "versions": {
            **{name: _version(name) for name in ("mcap", "rosbags")},
            "miracle-reader": miracle_reader.__version__,
        },
    }


def _metas(target: Path, entries: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The ``episode`` record of every copied (hash-checked) episode, in manifest order."""
    try:
        return [read_episode_meta(target / e["path"]) for e in entries]
    except ReaderError as err:
        raise HandoffInputError(str(err)) from err


def _bag_job(job: tuple[Path, Path, int | str | None]) -> int:
    """One bag (a module-level function, so a process pool can run it); returns its message count."""
    return sum(write_bag(*job).messages.values())


def _simulation(config: HandoffConfig) -> dict[str, Any] | None:
    """The simulator's marker (seed, participants, build, experiments), when ``--simulation`` names it."""
    if config.simulation is None:
        return None
    try:
        marker = json.loads(config.simulation.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise HandoffInputError(f"{config.simulation}: unreadable simulator marker ({err})") from err
    keys = ("participants", "seed", "build", "experiments")
    if (
        not isinstance(marker, dict)
        or marker.get("format") != SIMULATION_FORMAT
        or not all(k in marker for k in keys)
    ):
        msg = (
            f"{config.simulation}: not a `miracle simulate` marker ({SIMULATION_FORMAT}); "
            "pass RAW/.miracle-simulate.json"
        )
        raise HandoffInputError(msg)
    return {k: marker[k] for k in keys}


def _splits(target: Path, manifest: dict[str, Any], metas: list[dict[str, Any]]) -> dict[str, Any] | None:
    """``splits.json``: the dataset's (copied with its reports), else computed the same way here from the
    episodes' layouts (``metas``, in manifest order)."""
    if any(r["path"] == SPLITS_FILE for r in manifest.get("reports", [])):
        loaded: dict[str, Any] = json.loads((target / SPLITS_FILE).read_text(encoding="utf-8"))
        listed = sorted(p for fold in loaded.get("folds", []) for p in fold.get("participants", []))
        if listed != sorted({e["participant"] for e in manifest["episodes"]}):
            msg = (
                f"{SPLITS_FILE}: its folds do not hold exactly the dataset's "
                "participants (sessions were added since); run `miracle tiers` on the dataset again"
            )
            raise HandoffInputError(msg)
        if loaded.get("format_version") != SPLITS_FORMAT_VERSION:
            msg = (
                f"{SPLITS_FILE}: format {loaded.get('format_version')!r} (participants dealt in pseudonym "
                "order, which puts people sharing a layout in both train and test); run `miracle tiers` "
                f"on the dataset again to write format {SPLITS_FORMAT_VERSION} (layout groups)"
            )
            raise HandoffInputError(msg)
        return loaded
    layouts = [layout_of(m) for m in metas]
    record = splits_record(manifest["episodes"], DEFAULT_FOLDS, layouts=layouts)
    if record is not None:
        atomic_write_json(target / SPLITS_FILE, record)
    return record


def _write_bags(config: HandoffConfig, entries: list[dict[str, Any]], target: Path) -> int:
    (target / "rosbag2").mkdir()
    jobs = [(target / e["path"], target / "rosbag2" / Path(e["path"]).stem, e["tier"]) for e in entries]
    spec = ExecutorSpec(kind="local", workers=config.workers)
    with tqdm(total=len(jobs), desc="handoff: rosbag2", unit="bag", disable=not config.progress) as bar:
        bags = len(map_ordered(_bag_job, jobs, spec, progress=bar.update, describe=lambda j: j[1].name))
    write_ros_package(target, _version("miracle-nav"), config.maintainer)
    return bags


def _describe(target: Path, version: str) -> float | None:
    """``info.json`` and ``stats.json``, from the bundle's episodes read by the bundle's reader; returns
    the median frame interval (s)."""
    try:
        ds = open_dataset(target)
        frames = ds.frames()
    except ReaderError as err:
        raise HandoffInputError(str(err)) from err
    info = dataset_info(ds, frames, version)
    atomic_write_json(target / "info.json", info)
    atomic_write_json(target / "stats.json", dataset_stats(frames))
    median = info["sampling"]["interval_s"].get("quantiles", {}).get("q50")
    return None if median is None else float(median)


def _write_croissant(
    config: HandoffConfig, manifest: dict[str, Any], target: Path, summary: str, version: str
) -> None:
    """``croissant.json`` (after ``info.json``, whose features it describes)."""
    info = json.loads((target / "info.json").read_text(encoding="utf-8"))
    record = croissant_record(
        title=config.title,
        description=summary,
        licence=config.licence,
        version=version,
        manifest=manifest,
        manifest_sha256=sha256_file(target / "manifest.json"),
        episode_sizes={e["path"]: (target / e["path"]).stat().st_size for e in manifest["episodes"]},
        features=info["features"],
        keywords=TAGS,
    )
    atomic_write_json(target / "croissant.json", record)


def _build(config: HandoffConfig, manifest: dict[str, Any], target: Path) -> HandoffResult:
    entries = manifest["episodes"]
    bar = tqdm(entries, desc="handoff: episodes", unit="ep", disable=not config.progress)
    episode_bytes = copy_dataset_files(config.dataset, target, manifest, bar)
    write_schemas(target)
    wheel = copy_reader(target)
    simulation, metas = _simulation(config), _metas(target, entries)
    splits = _splits(target, manifest, metas)  # refused early if wrong
    atomic_write_text(target / "LICENSE.md", licence_text(config.licence, config.title, config.maintainer))
    extent = max((max(m["room_size"][0], m["room_size"][2]) for m in metas), default=10.0)
    atomic_write_json(target / LAYOUT_FILES["mcap"], layout(extent, "mcap"))
    figure = write_paths_figure(target, manifest, metas)
    bags = 0
    if "rosbag2" in config.formats:
        bags = _write_bags(config, entries, target)
        atomic_write_json(target / LAYOUT_FILES["rosbag2"], layout(extent, "rosbag2"))
    batches = ingest_batches(target, manifest)
    version = dataset_version(manifest, batches, config.dataset_version)
    median_dt = _describe(target, version)  # after splits.json, which it counts episodes by
    facts_bundle = BundleFacts(
        episode_bytes, bags, ROS_DISTRO, figure, version, splits, simulation, median_dt, wheel
    )
    card = render_card(card_facts(manifest, metas), config, facts_bundle)
    hub = front_matter(title=config.title, licence=config.licence, episodes=len(entries))
    atomic_write_text(target / "README.md", hub + card)
    atomic_write_text(target / "index.html", card_html(card, config.title))
    summary = card.split("\n\n", 2)[1].split(" This card follows", 1)[0]  # the card's first sentence
    _write_croissant(config, manifest, target, summary, version)
    tool = _version("miracle-nav")
    atomic_write_text(target / "CHANGELOG.md", changelog(version, manifest, batches, tool))
    cff = citation_cff(config.title, config.maintainer, version, config.licence, config.contact)
    atomic_write_text(target / "CITATION.cff", cff)
    atomic_write_json(target / "bundle.json", _bundle_record(config, manifest, bags, facts_bundle))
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
