"""The reader's one error type: every message names the file and says what to do."""

from __future__ import annotations

__all__ = ["ReaderError"]


class ReaderError(ValueError):
    """A dataset, bundle or episode file is missing, damaged, tampered with or of another format version."""
