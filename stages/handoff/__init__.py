"""Handoff: bundle a dataset for other labs (MCAP and rosbag2, dataset card, licence, Foxglove layout,
BagIt-style fixity). Entry point :func:`run`; ``miracle handoff DATASET --out BUNDLE``."""

from __future__ import annotations

from typing import TYPE_CHECKING

from stages.common.lazy import lazy_exports
from stages.handoff.config import FORMATS, HandoffConfig

if TYPE_CHECKING:  # loaded on first use (stages/common/lazy.py): the config imports cheaply
    from stages.handoff.run import HandoffResult, run

__all__ = ["FORMATS", "HandoffConfig", "HandoffResult", "run"]
lazy_exports(__name__, {"HandoffResult": "stages.handoff.run", "run": "stages.handoff.run"})
