"""Errors of the ingest stage."""

from __future__ import annotations

from schemas.errors import ConfigError, InputError

__all__ = ["IngestConfigError", "KeyFileError", "NothingIngestedError", "RawFolderError"]


class IngestConfigError(ConfigError):
    """An ingest option is out of range or inconsistent."""


class KeyFileError(ConfigError):
    """The pseudonym key file is missing, unreadable, too short or in a forbidden place."""


class RawFolderError(InputError):
    """The raw folder is missing or holds no DeFINE session."""


class NothingIngestedError(InputError):
    """Every movement file was rejected: no episode was written."""
