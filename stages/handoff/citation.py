"""The bundle's version, ``CHANGELOG.md`` and ``CITATION.cff`` (the dataset and the paper it follows).

The dataset version is semantic (``MAJOR.MINOR.PATCH``): MAJOR is the episode format version (a reader of
another major cannot read the episodes), MINOR counts the ingest batches after the first (``miracle ingest
--add``, each with its report), PATCH is 0. ``--dataset-version`` overrides it (for example to bump PATCH
when only the card changed). The changelog is computed from the dataset's own history, the manifest's
ingest reports, so it never disagrees with the data; nothing in it depends on the clock.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

from stages.handoff.errors import HandoffInputError

__all__ = ["SEMVER", "changelog", "citation_cff", "dataset_version", "ingest_batches"]

SEMVER = re.compile(r"^(0|[1-9][0-9]*)\.(0|[1-9][0-9]*)\.(0|[1-9][0-9]*)$")
_REPORT = re.compile(r"^reports/ingest_report(?:_([0-9]+))?\.json$")
PAPER: dict[str, Any] = {
    "title": "MIRACLE: Inverse Reinforcement and Curriculum Learning Model for Human-inspired Mobile "
    "Robot Navigation",
    "authors": (("Gunukula", "Nihal"), ("Tiwari", "Kshitij"), ("Bera", "Aniket")),
    "year": 2023,
    "identifier": "arXiv:2312.03651",
    "url": "https://arxiv.org/abs/2312.03651",
}
DEFINE: dict[str, Any] = {
    "title": "DeFINE: Delayed Feedback based Immersive Navigation Environment for Studying Goal-Directed "
    "Human Navigation",
    "authors": (("Tiwari", "Kshitij"),),
    "year": 2021,
    "journal": "Behavior Research Methods",
}


def ingest_batches(bundle: Path, manifest: dict[str, Any]) -> list[dict[str, Any]]:
    """The ingest reports of the dataset, oldest first: ``[{path, sessions, episodes, participants}]``."""
    found = []
    for report in manifest.get("reports", []):
        match = _REPORT.fullmatch(report["path"])
        if match is None:
            continue
        try:
            data = json.loads((bundle / report["path"]).read_text(encoding="utf-8"))
        except (OSError, ValueError) as err:
            raise HandoffInputError(f"{bundle / report['path']}: unreadable ingest report ({err})") from err
        sessions = data.get("sessions", [])
        kept = [s for s in sessions if isinstance(s, dict)]
        found.append(
            {
                "order": int(match.group(1) or 1),
                "path": report["path"],
                "sessions": len(kept),
                "participants": len({s.get("participant") for s in kept}),
                "episodes": sum(int(s.get("episodes") or 0) for s in kept),
            }
        )
    return sorted(found, key=lambda b: b["order"])


def dataset_version(manifest: dict[str, Any], batches: list[dict[str, Any]], override: str) -> str:
    """``override`` when given, else ``<format_version>.<batches - 1>.0``."""
    if override:
        return override
    return f"{int(manifest['format_version'])}.{max(len(batches) - 1, 0)}.0"


def changelog(version: str, manifest: dict[str, Any], batches: list[dict[str, Any]], tool: str) -> str:
    """``CHANGELOG.md``: this version, then what each ingest batch added (newest first)."""
    counts = manifest["counts"]
    head = (
        "# Changelog\n\nVersions are semantic: MAJOR = the episode format version (docs/FORMAT.md of "
        "MIRACLE), MINOR = sessions added with `miracle ingest --add`, PATCH = a new bundle of the same "
        "data.\n\n"
        f"## {version}\n\n- {counts['episodes']:,} episodes of {counts['participants']:,} participants, "
        f"episode format version {manifest['format_version']}, bundled by MIRACLE {tool}.\n"
    )
    lines = []
    for number, batch in reversed(list(enumerate(batches, start=1))):
        what = "first ingest" if number == 1 else f"sessions added (batch {number})"
        lines.append(
            f"- {what}: {batch['sessions']:,} sessions of {batch['participants']:,} participants "
            f"(`{batch['path']}`)."
        )
    return head + "".join(line + "\n" for line in lines)


def _persons(authors: tuple[tuple[str, str], ...], indent: str) -> str:
    return "".join(
        f'{indent}- family-names: "{family}"\n{indent}  given-names: "{given}"\n' for family, given in authors
    )


def _quoted(text: str) -> str:
    return json.dumps(text, ensure_ascii=False)  # a JSON string is a valid YAML double-quoted scalar


def citation_cff(title: str, maintainer: str, version: str, licence: str, contact: str) -> str:
    """``CITATION.cff`` (Citation File Format 1.2.0): the dataset, preferring the paper it follows."""
    contact_block = f"contact:\n  - name: {_quoted(contact)}\n" if contact else ""
    return (
        "cff-version: 1.2.0\n"
        'message: "If you use this dataset, please cite it and the MIRACLE paper (preferred-citation)."\n'
        "type: dataset\n"
        f"title: {_quoted(title)}\n"
        f"version: {_quoted(version)}\n"
        f"license: {_quoted(licence)}\n"
        f"authors:\n  - name: {_quoted(maintainer)}\n"
        f"{contact_block}"
        "preferred-citation:\n"
        "  type: article\n"
        f"  title: {_quoted(PAPER['title'])}\n"
        f"  authors:\n{_persons(PAPER['authors'], '    ')}"
        f"  year: {PAPER['year']}\n"
        f"  url: {_quoted(PAPER['url'])}\n"
        f"  identifiers:\n    - type: other\n      value: {_quoted(PAPER['identifier'])}\n"
        "references:\n"
        "  - type: article\n"
        f"    title: {_quoted(DEFINE['title'])}\n"
        f"    authors:\n{_persons(DEFINE['authors'], '      ')}"
        f"    year: {DEFINE['year']}\n"
        f"    journal: {_quoted(DEFINE['journal'])}\n"
    )
