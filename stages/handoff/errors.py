"""Errors of the handoff stage: each names the file, the problem and the fix on one line."""

from __future__ import annotations

from schemas.errors import ArtifactError, ConfigError, InputError

__all__ = ["BundleError", "HandoffConfigError", "HandoffInputError"]


class HandoffConfigError(ConfigError):
    """A handoff option is out of range (unknown format, unknown licence, output inside the dataset)."""


class HandoffInputError(InputError):
    """The dataset to bundle is missing or not a MIRACLE dataset."""


class BundleError(ArtifactError):
    """A bundle is incomplete, changed, or holds files its ``manifest-sha256.txt`` does not list."""
