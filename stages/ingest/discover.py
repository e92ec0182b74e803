"""Find DeFINE sessions under a raw study folder, and read a session's files.

A session is a folder ``<experiment>/<ppid>/S<nnn>/`` (anywhere below RAW, several experiment folders
allowed) holding ``player_movement*.csv`` files. A movement file in a folder of another shape is still
found, and later rejected with a reason: every movement file is accounted for. The walk does not follow
symlinked folders; a symlinked file that resolves outside RAW is not read. Nothing is ever written here.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

from stages.ingest.errors import RawFolderError
from stages.ingest.parse import MAX_FILE_BYTES

__all__ = ["SESSION_FILES", "SessionFiles", "SessionRef", "discover_sessions", "load_session"]

MOVEMENT = re.compile(r"player_movement.*\.csv", re.IGNORECASE | re.DOTALL)  # DOTALL: "\n" in names
SESSION_DIR = re.compile(r"S(\d{1,3})")
#: The session files ingest reads besides the movement files.
SESSION_FILES = (
    "trial_results.csv",
    "participant_details.json",
    "notes.json",
    "log.csv",
    "scenarioSettings.json",
    "environmentSettings.json",
    "locomotionSettings.json",
    "scoreSettings.json",
)


@dataclass(frozen=True)
class SessionRef:
    """Where a session is. ``session`` is None when the folder is not ``<experiment>/<ppid>/S<nnn>``."""

    folder: Path
    experiment: str
    ppid: str
    session: int | None
    movement_files: tuple[str, ...]


@dataclass(frozen=True)
class SessionFiles:
    """A session's file contents (None where absent or unreadable). ``movement`` maps file name -> bytes;
    ``unreadable`` maps the movement files that could not be read to the reason."""

    ref: SessionRef
    files: dict[str, bytes | None]
    movement: dict[str, bytes]
    unreadable: dict[str, str]


def discover_sessions(raw: Path) -> list[SessionRef]:
    """Every folder below ``raw`` holding movement files, sorted by path; raise if there is none."""
    raw = Path(raw)
    if not raw.is_dir():
        msg = f"RAW {raw}: not a folder; point it at a DeFINE study folder (<experiment>/<ppid>/S<nnn>/)"
        raise RawFolderError(msg)
    found: list[SessionRef] = []
    for folder, dirs, files in os.walk(raw, followlinks=False):
        dirs.sort()
        movement = tuple(sorted(f for f in files if MOVEMENT.fullmatch(f)))
        if not movement:
            continue
        path = Path(folder)
        rel = path.relative_to(raw).parts
        match = SESSION_DIR.fullmatch(path.name)
        shaped = match is not None and len(rel) >= 3
        found.append(
            SessionRef(
                folder=path,
                experiment=rel[-3] if shaped else "",
                ppid=rel[-2] if shaped else (rel[-1] if rel else raw.name),
                session=int(match.group(1)) if shaped and match else None,
                movement_files=movement,
            )
        )
    if not found:
        msg = f"RAW {raw}: holds no DeFINE session (no player_movement_T<ttt>.csv below it); check the path"
        raise RawFolderError(msg)
    return sorted(found, key=lambda r: str(r.folder))


def _read(path: Path, root: Path) -> bytes | str:
    """The file's bytes, or why it was not read."""
    try:
        if path.is_symlink() and not path.resolve().is_relative_to(root):
            return "symlink pointing outside the raw folder (not read)"
        if not path.is_file():
            return "missing or not a regular file"
        if path.stat().st_size > MAX_FILE_BYTES:
            return f"larger than {MAX_FILE_BYTES // 2**20} MiB (not read)"
        return path.read_bytes()
    except OSError as err:
        return f"unreadable ({err.strerror or type(err).__name__})"
    except RuntimeError:  # Path.resolve() on a symlink loop (Python < 3.13)
        return "unreadable (symlink loop)"


def load_session(ref: SessionRef, raw: Path) -> SessionFiles:
    """Read the session's files (read-only)."""
    root = Path(raw).resolve()
    files: dict[str, bytes | None] = {}
    for name in SESSION_FILES:
        data = _read(ref.folder / name, root)
        files[name] = data if isinstance(data, bytes) else None
    movement: dict[str, bytes] = {}
    unreadable: dict[str, str] = {}
    for name in ref.movement_files:
        data = _read(ref.folder / name, root)
        if isinstance(data, bytes):
            movement[name] = data
        else:
            unreadable[name] = data
    return SessionFiles(ref=ref, files=files, movement=movement, unreadable=unreadable)
