"""The bundle side of ``miracle verify``: what a bundle adds to a dataset, checked with the bundle alone.

A bundle (``miracle handoff``) is a dataset folder plus its card, licence, schemas, Foxglove layout,
optional rosbag2 bags and ``manifest-sha256.txt``. :func:`check_bundle` returns one line per finding:

- fixity: every file listed in ``manifest-sha256.txt`` present and unchanged, no file unlisted
  (the reader's :func:`miracle_reader.fixity.check_checksums`, which ``python -m miracle_reader verify``
  runs too);
- croissant: ``croissant.json`` lists exactly the manifest's episode files with their SHA-256
  (:func:`miracle_reader.verify.croissant_findings`);
- schemas: ``schemas/json`` of the bundle equal to this version's (the episodes are validated against them);
- reader: ``reader/`` (sources and the wheel in ``reader/dist``) equal to this version's
  :mod:`miracle_reader`, the reader the episodes were tested with;
- rosbag2: one bag per manifest episode, each opened with ``rosbags`` and holding one pose, one ``/clock``
  and one ``/tf`` (room -> participant) message per kept row;
- text: every text file the bundle adds (card, licence, layout, bag metadata, ROS package) passed to
  ``scan_text`` (the dataset verifier's personal-data scan) with the bundle's own topic names
  (:data:`KNOWN_TOPICS`, which look like paths) masked first.

:func:`verify_bundle` runs these and :func:`stages.verify.dataset.verify_dataset` on the bundle (the
episodes, ``manifest.json`` and reports are checked as in any dataset); the dataset verifier's text
findings in the files the bundle adds are replaced by the masked scan here.
"""

from __future__ import annotations

import json
import re
import zipfile
from collections.abc import Callable
from pathlib import Path

from miracle_reader import fixity
from miracle_reader.errors import ReaderError
from miracle_reader.verify import CROISSANT, Progress, croissant_findings, no_progress

import schemas
from schemas.errors import ArtifactError
from stages.common.io.bagit import CHECKSUMS, check_checksums, listed_files
from stages.common.io.episode_io import CHANNELS, read_manifest
from stages.common.io.reader_files import reader_sources
from stages.verify.dataset import VerifyResult, verify_dataset
from stages.verify.scan import scan_text_for_personal_data

__all__ = [
    "ADDED_BY_BUNDLE",
    "KNOWN_TOPICS",
    "PLACEHOLDER_EMAIL",
    "check_bundle",
    "is_bundle",
    "verify_bundle",
]

#: Topic names a bundle's own files mention: the episode channels, the rosbag2 form's extra topics and
#: the Foxglove layout's script outputs. Only these exact names are masked before the text scan.
KNOWN_TOPICS = tuple(
    sorted(
        {topic for topic, _, _ in CHANNELS}
        | {
            "/tf_static",
            "/clock",
            "/episode",
            "/participant/path",
            "/miracle/participant_path",
            "/miracle/stimulus_path",
        },
        key=len,
        reverse=True,
    )
)
#: Files and folders a bundle adds to the dataset it was made from.
ADDED_BY_BUNDLE = (
    "README.md",
    "index.html",
    "LICENSE.md",
    "bundle.json",
    CROISSANT,
    CHECKSUMS,
    "foxglove/",
    "rosbag2/",
    "ros2/",
    "schemas/",
)
_PUBLISHED = ("contact", "maintainer", "title", "ethics", "funding")
#: The maintainer e-mail of the shipped ROS 2 package.xml (the format needs one; it reaches nobody).
PLACEHOLDER_EMAIL = "nobody@example.invalid"
_TOPIC_RE = re.compile(
    "(?:" + "|".join([*map(re.escape, KNOWN_TOPICS), r"/stimulus/fly_[1-9][0-9]{0,2}/pose"]) + r")(?![\w/])"
)

_TEXT_SUFFIXES = (".md", ".html", ".json", ".txt", ".yaml", ".msg", ".xml", ".cff")
_POSE_TOPIC = "/participant/pose"
#: bag topics with one message per kept row: the pose, the clock and the participant's TF frame
_PER_POSE = (_POSE_TOPIC, "/clock", "/tf")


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


def _reader_findings(folder: Path) -> list[str]:
    root = folder / "reader"
    if not root.is_dir():
        return [f"{root}: no reader; rebuild the bundle with this MIRACLE version"]
    expected = {rel: path.read_bytes() for rel, path in reader_sources().items() if path.is_file()}
    shipped = {p.relative_to(root).as_posix(): p for p in root.rglob("*") if p.is_file()}
    wheels = [rel for rel in shipped if rel.startswith("dist/") and rel.endswith(".whl")]
    findings = [
        f"{root / rel}: differs from this MIRACLE version's reader; rebuild the bundle"
        for rel, data in sorted(expected.items())
        if rel not in shipped or shipped[rel].read_bytes() != data
    ]
    findings += [
        f"{root / rel}: not part of the reader" for rel in sorted(set(shipped) - set(expected) - set(wheels))
    ]
    for rel in wheels:
        try:
            with zipfile.ZipFile(shipped[rel]) as wheel:
                packed = {
                    n: wheel.read(n) for n in wheel.namelist() if not n.split("/")[0].endswith(".dist-info")
                }
        except (OSError, zipfile.BadZipFile) as err:
            findings.append(f"{root / rel}: not a readable wheel ({err})")
            continue
        code = {k: v for k, v in expected.items() if "/" in k}
        if packed != code:
            findings.append(
                f"{root / rel}: the wheel's files differ from the reader's sources; rebuild the bundle"
            )
    if not wheels:
        findings.append(f"{root / 'dist'}: no wheel of the reader; rebuild the bundle")
    return findings


def _bag_findings(folder: Path, progress: Progress) -> list[str]:
    root = folder / "rosbag2"
    if not root.is_dir():
        return []
    from rosbags.rosbag2 import Reader  # noqa: PLC0415 (only bundles with bags need rosbags)

    expected = {Path(e["path"]).stem: int(e["rows"]) for e in read_manifest(folder)["episodes"]}
    bags = {p.name for p in root.iterdir() if p.is_dir()}
    findings = [f"{root / n}: bag missing for manifest episode {n}" for n in sorted(set(expected) - bags)]
    findings += [f"{root / n}: bag of no manifest episode; remove it" for n in sorted(bags - set(expected))]
    both = sorted(bags & set(expected))
    with progress("verify: rosbag2", len(both), "bag") as advance:
        for name in both:
            advance(1)
            try:
                with Reader(root / name) as reader:
                    counts = {
                        t: sum(c.msgcount for c in reader.connections if c.topic == t) for t in _PER_POSE
                    }
            except Exception as err:  # rosbags raises several types on damaged bags
                findings.append(f"{root / name}: rosbags cannot open the bag ({type(err).__name__}: {err})")
                continue
            findings += [
                f"{root / name}: {n} messages on {topic}, manifest.json says {expected[name]} rows"
                for topic, n in counts.items()
                if n != expected[name]
            ]
    return findings


def _published(folder: Path) -> list[str]:
    """Strings the bundle publishes on purpose (the card fields of ``bundle.json``: contact, maintainer, "
    "...)."""
    try:
        card = json.loads((folder / "bundle.json").read_text(encoding="utf-8")).get("card") or {}
    except (OSError, ValueError, AttributeError, RecursionError):
        return [PLACEHOLDER_EMAIL]
    return [PLACEHOLDER_EMAIL, *(str(card.get(k)) for k in _PUBLISHED if card.get(k))]


def _require_bundle(folder: Path) -> None:
    if not is_bundle(folder):
        msg = f"{folder}: no {CHECKSUMS}; not a bundle (verify it as a dataset or rebuild it)"
        raise ArtifactError(msg)


def _croissant(folder: Path) -> list[str]:
    try:
        episodes = {e["path"]: e["sha256"] for e in read_manifest(folder)["episodes"]}
    except ArtifactError as err:
        return [str(err)]
    return croissant_findings(folder, episodes)


def _bundle_findings(
    folder: Path, scan_text: Callable[[str], list[str]], progress: Progress = no_progress
) -> list[str]:
    """Schemas, reader, Croissant record, bags and the masked text scan (the fixity check has passed)."""
    findings = _schema_findings(folder) + _reader_findings(folder) + _croissant(folder)
    published = _published(folder)
    for rel in listed_files(folder):
        if rel.endswith(_TEXT_SUFFIXES) and not rel.startswith(("schemas/json/", "manifest.json")):
            text = _TOPIC_RE.sub("<topic>", (folder / rel).read_text(encoding="utf-8", errors="replace"))
            for value in published:
                text = text.replace(value, "<published>")
            findings += [f"{folder / rel}: possible personal data: {finding}" for finding in scan_text(text)]
    return findings + _bag_findings(folder, progress)


def check_bundle(folder: Path, scan_text: Callable[[str], list[str]]) -> list[str]:
    """Findings (one line each) of the bundle-only checks above; empty when the bundle is intact."""
    folder = Path(folder)
    _require_bundle(folder)
    fixity = check_checksums(folder)
    return fixity or _bundle_findings(folder, scan_text)  # a bad file makes every later check noise


def _added(finding: str) -> bool:
    where = finding.split(":", 1)[0]
    return any(where == a or (a.endswith("/") and where.startswith(a)) for a in ADDED_BY_BUNDLE)


def _fixity(folder: Path, progress: Progress) -> tuple[int, list[str]]:
    """``(files listed + 1, findings)`` of the reader's fixity check, with a bar over the files."""
    try:
        listed = len(fixity.read_checksums(folder))
        with progress("verify: fixity", listed, "file") as advance:
            return listed + 1, fixity.check_checksums(folder, progress=advance)
    except ReaderError as err:
        return 0, [str(err)]


def verify_bundle(folder: Path, *, progress: Progress = no_progress, workers: int = 1) -> VerifyResult:
    """Every check of a bundle, with the bundle alone: :func:`check_bundle` and the dataset checks."""
    folder = Path(folder)
    _require_bundle(folder)
    files, found = _fixity(folder, progress)
    if found:
        return VerifyResult(folder, files, 0, 0, tuple(found))
    dataset = verify_dataset(folder, progress=progress, workers=workers)
    own = _bundle_findings(folder, scan_text_for_personal_data, progress)
    kept = [f for f in dataset.findings if not _added(f)]
    return VerifyResult(folder, files, dataset.episodes_checked, dataset.messages_checked, (*kept, *own))
