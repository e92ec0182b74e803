"""BagIt-style fixity: ``manifest-sha256.txt`` lists every file of a folder with its SHA-256.

The file follows the payload-manifest format of BagIt (RFC 8493, section 2.1.3): one line per file,
``<hex sha256>  <path>``, paths relative to the folder with ``/`` separators, ``%``, CR and LF
percent-encoded, sorted by path. Every regular file below the folder is listed except the manifest itself.
:func:`check_checksums` compares a folder against its manifest and returns one line per finding: a listed
file that is missing, a file that is not listed (extra), or a file whose hash differs (changed).
"""

from __future__ import annotations

from pathlib import Path

from schemas.errors import ArtifactError
from stages.common.io.atomic import TMP_PREFIX, atomic_write_text
from stages.common.io.hashing import sha256_file

__all__ = ["CHECKSUMS", "check_checksums", "listed_files", "read_checksums", "write_checksums"]

CHECKSUMS = "manifest-sha256.txt"
_ENCODE = (("%", "%25"), ("\n", "%0A"), ("\r", "%0D"))


def _encode(path: str) -> str:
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


def write_checksums(root: Path) -> dict[str, str]:
    """Hash every file below ``root`` into ``root/manifest-sha256.txt``; return ``{path: sha256}``."""
    root = Path(root)
    stale = [p for p in listed_files(root) if Path(p).name.startswith(TMP_PREFIX)]
    if stale:
        msg = f"{root / stale[0]}: half-written temporary file; rerun the command that writes {root}"
        raise ArtifactError(msg)
    sums = {rel: sha256_file(root / rel) for rel in listed_files(root)}
    lines = "".join(f"{digest}  {_encode(rel)}\n" for rel, digest in sums.items())
    atomic_write_text(root / CHECKSUMS, lines)
    return sums


def read_checksums(root: Path) -> dict[str, str]:
    """Parse ``root/manifest-sha256.txt`` into ``{path: sha256}``; :class:`ArtifactError` if malformed."""
    path = Path(root) / CHECKSUMS
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError as err:
        msg = (
            f"{path}: missing; {root} is not a bundle (or lost its manifest): rebuild it with miracle handoff"
        )
        raise ArtifactError(msg) from err
    except (OSError, UnicodeDecodeError) as err:
        msg = f"{path}: unreadable ({err}); copy the bundle again from its source"
        raise ArtifactError(msg) from err
    sums: dict[str, str] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        digest, sep, rel = line.partition(" ")
        rel = _decode(rel.lstrip(" "))
        if not sep or len(digest) != 64 or any(c not in "0123456789abcdef" for c in digest) or not rel:
            msg = f"{path}:{number}: not a '<sha256>  <path>' line: {line[:80]!r}; copy the bundle again"
            raise ArtifactError(msg)
        if rel.startswith("/") or ".." in Path(rel).parts:
            msg = f"{path}:{number}: path {rel!r} points outside the bundle; the manifest was tampered with"
            raise ArtifactError(msg)
        sums[rel] = digest
    return sums


def check_checksums(root: Path) -> list[str]:
    """One line per missing, extra or changed file of ``root`` against its manifest (empty: all good)."""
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
    findings.extend(
        f"{root / rel}: extra file not listed in {CHECKSUMS}; remove it, or rebuild the bundle to include it"
        for rel in sorted(present - set(expected))
    )
    return findings
