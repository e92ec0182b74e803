"""Errors of the collect stage (configuration and settings files; refused posts are HTTP 4xx, not errors)."""

from __future__ import annotations

from schemas.errors import ConfigError, InputError

__all__ = ["CollectConfigError", "SettingsFileError"]


class CollectConfigError(ConfigError):
    """A ``miracle collect`` option is out of range or inconsistent."""


class SettingsFileError(InputError):
    """A DeFINE settings file is missing, not JSON, or lacks what the task needs."""
