"""Errors of the Go1 validation stage, each a subclass of the project's hierarchy."""

from __future__ import annotations

from schemas.errors import ArtifactError, ConfigError, InputError

__all__ = ["Go1ConfigError", "ModelError", "PolicyLoadError", "ScenarioError"]


class Go1ConfigError(ConfigError):
    """A validation setting is out of range."""


class ModelError(InputError):
    """The Go1 model cannot be found or compiled."""


class ScenarioError(InputError):
    """A scenarios file is unreadable, breaks its schema, or places something outside the room."""


class PolicyLoadError(ArtifactError):
    """The policy artifact is missing, tampered with or of another version."""
