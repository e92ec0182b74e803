"""Keyed pseudonyms and the key file.

``pseudonym(key, ppid) = "p-" + hex(HMAC-SHA256(key, ppid as UTF-8))[:12]``: the same key gives the same
pseudonyms on every run (a lab can add sessions later), and without the key a pseudonym cannot be linked
back to DeFINE's ppid (which encodes the session's date and time) by guessing ids.

The key file holds the secret bytes (surrounding whitespace stripped, at least 32 bytes). It must lie
outside the output folder and outside any dataset or bundle folder, is never printed or logged, and is
created only when asked (``--new-key``), with mode 0600 (written beside it, then linked into place) and
64 hex digits from :mod:`secrets`.
"""

from __future__ import annotations

import hashlib
import hmac
import os
import secrets
import tempfile
from pathlib import Path

from stages.common.io.episode_io import MANIFEST_NAME
from stages.ingest.errors import KeyFileError

__all__ = ["MIN_KEY_BYTES", "PSEUDONYM_HEX", "create_key", "load_key", "pseudonym"]

PSEUDONYM_HEX = 12
MIN_KEY_BYTES = 32


def pseudonym(key: bytes, ppid: str) -> str:
    """The participant's keyed pseudonym (see the module docstring)."""
    digest = hmac.new(key, ppid.encode("utf-8", errors="surrogateescape"), hashlib.sha256).hexdigest()
    return "p-" + digest[:PSEUDONYM_HEX]


def create_key(path: Path) -> None:
    """Write a new random key to ``path`` (owner-only); refuse to overwrite an existing file.

    The key is written to an owner-only temporary file beside ``path``, fsynced, then hard-linked to
    ``path`` (which fails if it exists): a crash leaves no key or the whole key, never an empty or half
    file that would block or weaken every later run. Temporaries of an earlier crash are removed first.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    prefix = f".tmp-{path.name}-"
    for stale in path.parent.glob(f"{prefix}*"):
        stale.unlink(missing_ok=True)
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=prefix, dir=path.parent)  # mode 0600
    except OSError as err:
        msg = f"--key {path}: cannot create the key file ({err.strerror}); choose a writable place"
        raise KeyFileError(msg) from err
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(secrets.token_hex(32) + "\n")
            handle.flush()
            os.fsync(handle.fileno())
        os.link(tmp, path)
    except FileExistsError as err:
        msg = (
            f"--key {path}: already exists; drop --new-key to use it (a new key would change every pseudonym)"
        )
        raise KeyFileError(msg) from err
    except OSError as err:
        msg = f"--key {path}: cannot create the key file ({err.strerror}); choose a writable place"
        raise KeyFileError(msg) from err
    finally:
        tmp.unlink(missing_ok=True)


def _is_artifact(folder: Path) -> bool:
    """True for a dataset (``manifest.json``) or a bundle (``manifest-sha256.txt``) folder."""
    # imported here: the bagit module brings the reader package and pandas, which no ingest worker needs
    from stages.common.io.bagit import CHECKSUMS  # noqa: PLC0415

    return (folder / MANIFEST_NAME).is_file() or (folder / CHECKSUMS).is_file()


def load_key(path: Path, *, new_key: bool, out: Path) -> bytes:
    """The key bytes from ``path`` (created first if ``new_key`` and absent); refused inside ``out`` or
    inside any dataset or bundle folder (where a handoff or a copy could carry it away)."""
    path = Path(path)
    if path.resolve().is_relative_to(Path(out).resolve()):
        msg = f"--key {path}: lies inside the output folder {out}; keep the key outside the dataset"
        raise KeyFileError(msg)
    artifact = next((p for p in path.resolve().parents if _is_artifact(p)), None)
    if artifact is not None:
        msg = (
            f"--key {path}: lies inside the dataset or bundle {artifact}; keep the key outside every dataset"
        )
        raise KeyFileError(msg)
    if not path.exists():
        if not new_key:
            msg = (
                f"--key {path}: no such key file; pass the key used for this study, or add --new-key to "
                "create one (new pseudonyms)"
            )
            raise KeyFileError(msg)
        create_key(path)
    try:
        key = path.read_bytes().strip()
    except OSError as err:
        msg = f"--key {path}: cannot read the key file ({err.strerror}); check its permissions"
        raise KeyFileError(msg) from err
    if len(key) < MIN_KEY_BYTES:
        msg = f"--key {path}: key is shorter than {MIN_KEY_BYTES} bytes; use --new-key with a new path"
        raise KeyFileError(msg)
    return key
