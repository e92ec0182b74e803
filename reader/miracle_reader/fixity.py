"""Fixity of a dataset or bundle: files against ``manifest-sha256.txt`` (BagIt) or ``manifest.json``.

``manifest-sha256.txt`` follows BagIt's payload manifest (RFC 8493, 2.1.3): one ``<hex sha256>  <path>``
line per file, paths relative with ``/`` separators, ``%``, CR and LF percent-encoded, sorted; every
regular file below the bundle is listed except the manifest itself. ``sha256sum -c`` checks it too.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from pathlib import Path

from miracle_reader.errors import ReaderError

__all__ = ["CHECKSUMS", "check_checksums", "encode_path", "listed_files", "read_checksums", "sha256_file"]

CHECKSUMS = "manifest-sha256.txt"
_ENCODE = (("%", "%25"), ("\n", "%0A"), ("\r", "%0D"))
_HEX = frozenset("0123456789abcdef")


def sha256_file(path: Path) -> str:
    """Hex SHA-256 of the file at ``path``, streamed."""
    digest = hashlib.sha256()
    with Path(path).open("rb") as handle:
        while chunk := handle.read(1 << 20):
            digest.update(chunk)
    return digest.hexdigest()


def encode_path(path: str) -> str:
    """A relative path as a manifest line writes it (``%``, LF, CR percent-encoded)."""
    for raw, code in _ENCODE:
        path = path.replace(raw, code)
    return path


def _decode(path: str) -> str:
    for raw, code in reversed(_ENCODE):
        path = path.replace(code, raw)
    return path


def listed_files(root: Path) -> list[str]:
    """Relative paths of every file below ``root`` that the manifest covers (all but itself), sorted."""
    root = Path(root)
    found = []
    for path in root.rglob("*"):
        if path.is_file() or path.is_symlink():
            rel = path.relative_to(root).as_posix()
            if rel != CHECKSUMS:
                found.append(rel)
    return sorted(found)


def read_checksums(root: Path) -> dict[str, str]:
    """Parse ``root/manifest-sha256.txt`` into ``{path: sha256}``; :class:`ReaderError` if malformed."""
    path = Path(root) / CHECKSUMS
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError as err:
        msg = (
            f"{path}: missing; {root} is not a bundle (or lost its manifest): rebuild it with miracle handoff"
        )
        raise ReaderError(msg) from err
    except (OSError, UnicodeDecodeError) as err:
        raise ReaderError(f"{path}: unreadable ({err}); copy the bundle again from its source") from err
    sums: dict[str, str] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        digest, sep, rel = line.partition(" ")
        rel = _decode(rel.lstrip(" "))
        if not sep or len(digest) != 64 or not set(digest) <= _HEX or not rel:
            msg = f"{path}:{number}: not a '<sha256>  <path>' line: {line[:80]!r}; copy the bundle again"
            raise ReaderError(msg)
        if rel.startswith("/") or ".." in Path(rel).parts:
            msg = f"{path}:{number}: path {rel!r} points outside the bundle; the manifest was tampered with"
            raise ReaderError(msg)
        sums[rel] = digest
    return sums


def check_checksums(root: Path, progress: Callable[[int], None] | None = None) -> list[str]:
    """One line per missing, extra or changed file of ``root`` against its manifest (empty: all good);
    ``progress(1)`` after each listed file."""
    root = Path(root)
    expected = read_checksums(root)
    present = set(listed_files(root))
    findings: list[str] = []
    for rel, digest in expected.items():
        path = root / rel
        if rel not in present:
            findings.append(f"{path}: missing (listed in {CHECKSUMS}); copy the bundle again from its source")
        elif path.is_symlink():
            findings.append(f"{path}: is a symlink; a bundle holds regular files only, copy it with the data")
        else:
            actual = sha256_file(path)
            if actual != digest:
                findings.append(
                    f"{path}: changed (sha256 {actual[:12]}..., {CHECKSUMS} says {digest[:12]}...); "
                    "the file was modified or damaged, copy it again from the source"
                )
        if progress is not None:
            progress(1)
    findings.extend(
        f"{root / rel}: extra file not listed in {CHECKSUMS}; remove it, or rebuild the bundle to include it"
        for rel in sorted(present - set(expected))
    )
    return findings
