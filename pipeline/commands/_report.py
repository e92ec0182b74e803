"""What a doc-regenerating command (``miracle results``, ``miracle go1-doc``) prints and returns."""

from __future__ import annotations

from pathlib import Path

__all__ = ["report_update"]


def report_update(command: str, target: Path, *, changed: bool, check: bool, source: str, fix: str) -> int:
    """Print what a doc-regenerating command did to ``target`` from ``source``; its exit status (1 when
    ``check`` found a difference, whose fix is ``fix``)."""
    if check:
        if changed:
            print(f"{command}: {target} differs from {source}; {fix}")
            return 1
        print(f"{command}: {target} matches {source}")
        return 0
    print(f"{command}: {target} {'updated' if changed else 'already up to date'} from {source}")
    return 0
