"""Errors of the verify stage (findings are results, not errors: see ``VerifyResult.findings``)."""

from __future__ import annotations

from schemas.errors import ConfigError

__all__ = ["VerifyConfigError"]


class VerifyConfigError(ConfigError):
    """The folder to verify is missing or not a folder."""
