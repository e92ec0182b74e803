"""Curriculum tiers by trial index: ``miracle tiers DATASET``. Entry point :func:`run`."""

from __future__ import annotations

from typing import TYPE_CHECKING

from stages.common.lazy import lazy_exports
from stages.tiers.config import TiersConfig

if TYPE_CHECKING:  # loaded on first use (stages/common/lazy.py): the config imports cheaply
    from stages.tiers.run import TiersResult, run

__all__ = ["TiersConfig", "TiersResult", "run"]
lazy_exports(__name__, {"TiersResult": "stages.tiers.run", "run": "stages.tiers.run"})
