"""Errors of the simulate stage."""

from __future__ import annotations

from schemas.errors import ConfigError, InputError

__all__ = ["OutputNotEmptyError", "SimulateConfigError"]


class SimulateConfigError(ConfigError):
    """A simulation setting is out of range or inconsistent."""


class OutputNotEmptyError(InputError):
    """The output folder holds files that a previous simulation did not write."""
