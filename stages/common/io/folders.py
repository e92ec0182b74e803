"""The one "output must not overlap input" check of every stage config.

A stage that writes ``out`` from a folder it reads must never write into that folder (nor the folder into
its output): the same check, with the same one-line message, for ingest, sweep and handoff.
"""

from __future__ import annotations

from pathlib import Path

from schemas.errors import MiracleError

__all__ = ["overlap", "require_apart"]


def overlap(a: Path, b: Path) -> bool:
    """Whether one of the two folders is, or lies inside, the other (after resolving links)."""
    a, b = Path(a).resolve(), Path(b).resolve()
    return a == b or a.is_relative_to(b) or b.is_relative_to(a)


def require_apart(out: Path, source: Path, *, what: str, advice: str, error: type[MiracleError]) -> None:
    """Raise ``error("--out OUT and WHAT SOURCE overlap; ADVICE")`` when ``out`` and ``source`` overlap."""
    if overlap(out, source):
        raise error(f"--out {out} and {what} {source} overlap; {advice}")
