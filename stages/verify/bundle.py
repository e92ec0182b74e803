"""The bundle side of ``miracle verify``: what a bundle adds to a dataset, checked with the bundle alone.

A bundle (``miracle handoff``) is a dataset folder plus its card, licence, schemas, Foxglove layout,
optional rosbag2 bags and ``manifest-sha256.txt``. :func:`check_bundle` returns one line per finding:

- fixity: every file listed in ``manifest-sha256.txt`` present and unchanged, no file unlisted
  (:func:`stages.common.bagit.check_checksums`);
- schemas: ``schemas/json`` of the bundle equal to this version's (the episodes are validated against them);
- rosbag2: one bag per manifest episode, each opened with ``rosbags`` and holding one pose per kept row;
- text: every text file of the bundle (card, licence, layout, bag metadata, ...) passed to ``scan_text``,
  the dataset verifier's personal-data scan, which returns its findings for one text.

The episodes and ``manifest.json`` themselves are checked by the dataset verifier, as for any dataset.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import schemas
from schemas.errors import ArtifactError
from stages.common.bagit import CHECKSUMS, check_checksums, listed_files
from stages.common.episode_io import read_manifest

__all__ = ["check_bundle", "is_bundle"]

_TEXT_SUFFIXES = (".md", ".json", ".txt", ".yaml", ".msg", ".xml")
_POSE_TOPIC = "/participant/pose"


def is_bundle(folder: Path) -> bool:
    """True when ``folder`` holds ``manifest-sha256.txt`` (what makes a dataset folder a bundle)."""
    return (Path(folder) / CHECKSUMS).is_file()


def _schema_findings(folder: Path) -> list[str]:
    findings = []
    for name in schemas.available():
        path = folder / "schemas" / "json" / f"{name}.json"
        if path.is_file() and path.read_bytes() != schemas.schema_bytes(name):
            findings.append(
                f"{path}: differs from this MIRACLE version's schema {name!r}; verify with the version named "
                "in bundle.json (handoff_tool_version)"
            )
    return findings


def _bag_findings(folder: Path) -> list[str]:
    root = folder / "rosbag2"
    if not root.is_dir():
        return []
    from rosbags.highlevel import AnyReader  # noqa: PLC0415 (only bundles with bags need rosbags)

    expected = {Path(e["path"]).stem: int(e["rows"]) for e in read_manifest(folder)["episodes"]}
    bags = {p.name for p in root.iterdir() if p.is_dir()}
    findings = [f"{root / n}: bag missing for manifest episode {n}" for n in sorted(set(expected) - bags)]
    findings += [f"{root / n}: bag of no manifest episode; remove it" for n in sorted(bags - set(expected))]
    for name in sorted(bags & set(expected)):
        try:
            with AnyReader([root / name]) as reader:
                poses = sum(c.msgcount for c in reader.connections if c.topic == _POSE_TOPIC)
        except Exception as err:  # rosbags raises several types on damaged bags
            findings.append(f"{root / name}: rosbags cannot open the bag ({type(err).__name__}: {err})")
            continue
        if poses != expected[name]:
            findings.append(
                f"{root / name}: {poses} poses on {_POSE_TOPIC}, manifest.json says {expected[name]}"
            )
    return findings


def check_bundle(folder: Path, scan_text: Callable[[str], list[str]]) -> list[str]:
    """Findings (one line each) of the bundle-only checks above; empty when the bundle is intact."""
    folder = Path(folder)
    if not is_bundle(folder):
        msg = f"{folder}: no {CHECKSUMS}; not a bundle (verify it as a dataset or rebuild it)"
        raise ArtifactError(msg)
    findings = check_checksums(folder)
    if findings:  # a changed or missing file makes every later check noise
        return findings
    findings += _schema_findings(folder)
    for rel in listed_files(folder):
        if rel.endswith(_TEXT_SUFFIXES) and not rel.startswith(("schemas/json/", "manifest.json")):
            text = (folder / rel).read_text(encoding="utf-8", errors="replace")
            findings += [f"{folder / rel}: {finding}" for finding in scan_text(text)]
    findings += _bag_findings(folder)
    return findings
