"""Errors of the export stage."""

from __future__ import annotations

from schemas.errors import ArtifactError

__all__ = ["RunError"]


class RunError(ArtifactError):
    """The training run to export is incomplete or inconsistent."""
