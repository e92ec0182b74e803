"""BagIt-style fixity: ``manifest-sha256.txt`` lists every file of a folder with its SHA-256.

The file follows the payload-manifest format of BagIt (RFC 8493, section 2.1.3): one line per file,
``<hex sha256>  <path>``, paths relative to the folder with ``/`` separators, ``%``, CR and LF
percent-encoded, sorted by path. Every regular file below the folder is listed except the manifest itself.
:func:`check_checksums` compares a folder against its manifest and returns one line per finding: a listed
file that is missing, a file that is not listed (extra), or a file whose hash differs (changed). Reading
and checking are the reader's (:mod:`miracle_reader.fixity`, which bundles ship); writing is here.
"""

from __future__ import annotations

from pathlib import Path

from miracle_reader import fixity
from miracle_reader.errors import ReaderError

from schemas.errors import ArtifactError
from stages.common.io.atomic import TMP_PREFIX, atomic_write_text
from stages.common.io.hashing import sha256_file

__all__ = ["CHECKSUMS", "check_checksums", "listed_files", "read_checksums", "write_checksums"]

CHECKSUMS = fixity.CHECKSUMS


def listed_files(root: Path) -> list[str]:
    """Relative paths of every file below ``root`` that the manifest covers (all but itself), sorted."""
    return fixity.listed_files(root)


def write_checksums(root: Path) -> dict[str, str]:
    """Hash every file below ``root`` into ``root/manifest-sha256.txt``; return ``{path: sha256}``."""
    root = Path(root)
    stale = [p for p in listed_files(root) if Path(p).name.startswith(TMP_PREFIX)]
    if stale:
        msg = f"{root / stale[0]}: half-written temporary file; rerun the command that writes {root}"
        raise ArtifactError(msg)
    sums = {rel: sha256_file(root / rel) for rel in listed_files(root)}
    lines = "".join(f"{digest}  {fixity.encode_path(rel)}\n" for rel, digest in sums.items())
    atomic_write_text(root / CHECKSUMS, lines)
    return sums


def read_checksums(root: Path) -> dict[str, str]:
    """Parse ``root/manifest-sha256.txt`` into ``{path: sha256}``; :class:`ArtifactError` if malformed."""
    try:
        return fixity.read_checksums(root)
    except ReaderError as err:
        raise ArtifactError(str(err)) from err


def check_checksums(root: Path) -> list[str]:
    """One line per missing, extra or changed file of ``root`` against its manifest (empty: all good)."""
    try:
        return fixity.check_checksums(root)
    except ReaderError as err:
        raise ArtifactError(str(err)) from err
