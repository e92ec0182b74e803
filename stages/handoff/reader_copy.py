"""``BUNDLE/reader/``: the standalone reader, copied from the one the project itself loads data with.

The project's loader *is* :mod:`miracle_reader` (``reader/`` of the MIRACLE source tree, installed with the
project), so the bundle carries the very code that was tested with these episodes: ``pyproject.toml``,
``README.md`` and the package's modules, byte for byte (no ``__pycache__``). A receiving lab installs it
with ``pip install BUNDLE/reader`` (dependencies mcap, numpy, pandas; torch optional).
"""

from __future__ import annotations

from pathlib import Path

import miracle_reader

from stages.common.io.atomic import atomic_write_bytes
from stages.handoff.errors import BundleError

__all__ = ["READER_DIR", "copy_reader", "reader_sources"]

READER_DIR = "reader"
_TOP = ("pyproject.toml", "README.md")


def reader_sources() -> dict[str, Path]:
    """``{path inside BUNDLE/reader: source file}`` of the installed reader's source tree."""
    package = Path(miracle_reader.__file__).parent
    root = package.parent
    missing = [name for name in _TOP if not (root / name).is_file()]
    if missing:
        msg = (
            f"{root / missing[0]}: the reader's sources are not beside {package}; run the handoff from a "
            "MIRACLE source checkout (make setup installs it in place)"
        )
        raise BundleError(msg)
    files = {name: root / name for name in _TOP}
    for path in sorted(package.iterdir()):
        if path.is_file() and (path.suffix == ".py" or path.name == "py.typed"):
            files[f"{package.name}/{path.name}"] = path
    return files


def copy_reader(bundle: Path) -> int:
    """Copy the reader into ``bundle/reader``; return the number of files."""
    files = reader_sources()
    for rel, source in files.items():
        atomic_write_bytes(Path(bundle) / READER_DIR / rel, source.read_bytes())
    return len(files)
