"""Errors of the Go1 validation stage, each a subclass of the project's hierarchy.

A bad policy artifact is refused by ``stages.common.nav.policy.Policy.load`` with ``ArtifactError``.
"""

from __future__ import annotations

from schemas.errors import ConfigError, InputError

__all__ = ["Go1ConfigError", "ModelError", "ScenarioError"]


class Go1ConfigError(ConfigError):
    """A validation setting is out of range."""


class ModelError(InputError):
    """The Go1 model cannot be found or compiled."""


class ScenarioError(InputError):
    """A scenarios file is unreadable, breaks its schema, or places something outside the room."""
