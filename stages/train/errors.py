"""Errors of the training stage."""

from __future__ import annotations

from schemas.errors import ArtifactError, ConfigError, InputError

__all__ = ["CheckpointError", "DemoError", "NoCueError", "TrainConfigError"]


class DemoError(InputError):
    """An episode cannot be turned into a demonstration (too short, broken track, no stimulus)."""


class NoCueError(DemoError):
    """An episode has no stimulus sample an observer could see: it is left out of training and counted."""


class TrainConfigError(ConfigError):
    """A training setting is out of range."""


class CheckpointError(ArtifactError):
    """A checkpoint in the run folder is unreadable or from another configuration."""
