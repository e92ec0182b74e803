"""Errors of the tiers stage."""

from __future__ import annotations

from schemas.errors import ConfigError, InputError

__all__ = ["TiersConfigError", "TiersInputError"]


class TiersConfigError(ConfigError):
    """``--count`` or ``--edges`` do not describe a usable split."""


class TiersInputError(InputError):
    """The dataset cannot be split (no episodes, no trial numbers)."""
