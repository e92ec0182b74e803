"""Handoff: bundle a dataset for other labs (MCAP and rosbag2, dataset card, licence, Foxglove layout,
BagIt-style fixity). Entry point :func:`run`; ``miracle handoff DATASET --out BUNDLE``."""

from stages.handoff.config import FORMATS, HandoffConfig
from stages.handoff.run import HandoffResult, run

__all__ = ["FORMATS", "HandoffConfig", "HandoffResult", "run"]
