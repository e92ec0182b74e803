"""``BUNDLE/reader/``: the standalone reader, copied from the one the project itself loads data with.

The project's loader *is* :mod:`miracle_reader` (``reader/`` of the MIRACLE source tree, installed with the
project), so the bundle carries the very code that was tested with these episodes: ``pyproject.toml``,
``README.md`` and the package's modules, byte for byte (no ``__pycache__``), and the same files built into
a wheel, ``reader/dist/miracle_reader-<version>-py3-none-any.whl`` (written here, deterministically: fixed
timestamps, sorted entries). Installing the wheel (``pip install BUNDLE/reader/dist/*.whl``) builds
nothing and writes nothing into the bundle; ``pip install BUNDLE/reader`` builds it with ``flit_core``
(``reader/pyproject.toml``), which writes the wheel outside the source folder, so the bundle still
verifies afterwards. Dependencies: mcap, numpy, pandas; torch optional.
"""

from __future__ import annotations

import base64
import hashlib
import io
import tomllib
import zipfile
from pathlib import Path
from typing import Any

import miracle_reader

from stages.common.io.atomic import atomic_write_bytes
from stages.common.io.reader_files import READER_TOP_FILES
from stages.common.io.reader_files import reader_sources as installed_reader_sources
from stages.handoff.errors import BundleError

__all__ = ["READER_DIR", "copy_reader", "reader_sources", "reader_wheel"]

READER_DIR = "reader"


def reader_sources() -> dict[str, Path]:
    """``{path inside BUNDLE/reader: source file}`` of the installed reader's source tree."""
    files = installed_reader_sources()
    missing = [name for name in READER_TOP_FILES if not files[name].is_file()]
    if missing:
        package = Path(miracle_reader.__file__).parent
        msg = (
            f"{files[missing[0]]}: the reader's sources are not beside {package}; run the handoff from a "
            "MIRACLE source checkout (make setup installs it in place)"
        )
        raise BundleError(msg)
    return files


_EPOCH = (1980, 1, 1, 0, 0, 0)


def _metadata(project: dict[str, Any], readme: str) -> str:
    lines = [
        "Metadata-Version: 2.1",
        f"Name: {project['name']}",
        f"Version: {project['version']}",
        f"Summary: {project['description']}",
        f"License: {project.get('license', {}).get('text', '')}",
        f"Requires-Python: {project['requires-python']}",
    ]
    lines += [f"Requires-Dist: {dep}" for dep in project.get("dependencies", [])]
    for extra, deps in sorted(project.get("optional-dependencies", {}).items()):
        lines.append(f"Provides-Extra: {extra}")
        lines += [f'Requires-Dist: {dep} ; extra == "{extra}"' for dep in deps]
    lines.append("Description-Content-Type: text/markdown")
    return "\n".join(lines) + "\n\n" + readme


def _record_hash(data: bytes) -> str:
    return "sha256=" + base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()


def reader_wheel(files: dict[str, Path]) -> tuple[str, bytes]:
    """``(file name, bytes)`` of a pure-Python wheel of the reader (PEP 427), the same bytes every time."""
    project = tomllib.loads(files["pyproject.toml"].read_text(encoding="utf-8"))["project"]
    dist = f"{project['name'].replace('-', '_')}-{project['version']}"
    info = f"{dist}.dist-info"
    entries = {rel: path.read_bytes() for rel, path in files.items() if rel not in READER_TOP_FILES}
    entries[f"{info}/METADATA"] = _metadata(project, files["README.md"].read_text(encoding="utf-8")).encode()
    entries[f"{info}/WHEEL"] = (
        b"Wheel-Version: 1.0\nGenerator: miracle-handoff\nRoot-Is-Purelib: true\nTag: py3-none-any\n"
    )
    record = "".join(f"{rel},{_record_hash(data)},{len(data)}\n" for rel, data in sorted(entries.items()))
    entries[f"{info}/RECORD"] = (record + f"{info}/RECORD,,\n").encode()
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for rel in sorted(entries):
            item = zipfile.ZipInfo(rel, date_time=_EPOCH)
            item.compress_type = zipfile.ZIP_DEFLATED
            item.external_attr = 0o644 << 16
            archive.writestr(item, entries[rel])
    return f"{dist}-py3-none-any.whl", buf.getvalue()


def copy_reader(bundle: Path) -> str:
    """Copy the reader into ``bundle/reader`` and build its wheel there; return the wheel's path."""
    files = reader_sources()
    for rel, source in files.items():
        atomic_write_bytes(Path(bundle) / READER_DIR / rel, source.read_bytes())
    name, wheel = reader_wheel(files)
    atomic_write_bytes(Path(bundle) / READER_DIR / "dist" / name, wheel)
    return f"{READER_DIR}/dist/{name}"
