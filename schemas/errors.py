"""The project's one exception hierarchy.

Every error a user can meet derives from :class:`MiracleError`. Messages name the file, the value and what
to do, on one line, so the CLI can print ``miracle: error: <message>`` and exit non-zero. Stage packages add
their own subclasses in their ``errors.py``; this module lives in ``schemas`` because it is the one package
every other package may import.
"""

from __future__ import annotations

__all__ = [
    "ArtifactError",
    "ConfigError",
    "InputError",
    "LockError",
    "MiracleError",
    "SchemaError",
]


class MiracleError(Exception):
    """Root of every error the pipeline raises on purpose."""


class ConfigError(MiracleError):
    """A configuration value is out of range or inconsistent."""


class InputError(MiracleError):
    """An input file or folder is missing, unreadable or not what the stage expects."""


class SchemaError(MiracleError):
    """A record does not match its data contract in ``schemas/``."""


class ArtifactError(MiracleError):
    """An artifact (dataset, run, policy, bundle) is incomplete, tampered with or of another version."""


class LockError(MiracleError):
    """Another run holds the output folder's lock."""
