"""Errors of the sweep stage."""

from __future__ import annotations

from schemas.errors import ArtifactError, ConfigError

__all__ = ["GridError", "SweepConfigError", "SweepRunError"]


class SweepConfigError(ConfigError):
    """A sweep option is out of range or inconsistent."""


class GridError(SweepConfigError):
    """The grid (file or inline text) cannot be read or names an unknown axis or value."""


class SweepRunError(ArtifactError):
    """A run of the sweep is missing its metrics or they do not belong to the planned point."""
