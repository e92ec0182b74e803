"""The standalone reader's source files: what a bundle's ``reader/`` holds (handoff copies them, verify
compares a bundle's copy with them)."""

from __future__ import annotations

from pathlib import Path

import miracle_reader

__all__ = ["READER_TOP_FILES", "reader_sources"]

#: The files beside the package in ``reader/`` (absent when the reader is installed, not in place).
READER_TOP_FILES = ("pyproject.toml", "README.md")


def reader_sources() -> dict[str, Path]:
    """``{path inside BUNDLE/reader: source file}`` of the installed reader: :data:`READER_TOP_FILES` beside
    the package (they may be missing), then the package's modules and ``py.typed``, sorted."""
    package = Path(miracle_reader.__file__).parent
    files = {name: package.parent / name for name in READER_TOP_FILES}
    for path in sorted(package.iterdir()):
        if path.is_file() and (path.suffix == ".py" or path.name == "py.typed"):
            files[f"{package.name}/{path.name}"] = path
    return files
