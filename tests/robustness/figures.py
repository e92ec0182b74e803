"""The suite's figures (kills survived, mutations tried, markers planted, leaks found) for the lead to quote.

Each test records its own counts under its node id with :func:`record`; at the end of a pytest session
(every xdist worker too) the counts are merged into ``out/robustness/figures.json`` under a file lock, and
``totals`` are recomputed over every entry. Rerunning a test overwrites its own entry, never adds to it.
"""

from __future__ import annotations

import fcntl
import json
import os
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
FIGURES = Path(os.environ.get("MIRACLE_ROBUSTNESS_FIGURES", REPO / "out" / "robustness" / "figures.json"))

_PENDING: dict[str, Counter[str]] = {}


def record(test_id: str, **counts: int) -> None:
    """Add ``counts`` (e.g. ``kills=1``) to the entry of ``test_id`` in this session."""
    _PENDING.setdefault(test_id, Counter()).update(counts)


def flush() -> Path | None:
    """Merge this session's entries into :data:`FIGURES` (locked read-modify-write); return its path."""
    if not _PENDING:
        return None
    FIGURES.parent.mkdir(parents=True, exist_ok=True)
    with (FIGURES.parent / ".figures.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            entries = json.loads(FIGURES.read_text(encoding="utf-8")).get("entries", {})
        except (OSError, ValueError):
            entries = {}
        entries.update({k: dict(sorted(v.items())) for k, v in _PENDING.items()})
        totals: Counter[str] = Counter()
        for counts in entries.values():
            totals.update(counts)
        text = json.dumps(
            {"totals": dict(sorted(totals.items())), "entries": entries}, indent=2, sort_keys=True
        )
        tmp = FIGURES.with_suffix(".json.tmp")
        tmp.write_text(text + "\n", encoding="utf-8")
        tmp.replace(FIGURES)
    _PENDING.clear()
    return FIGURES
