"""Curriculum tiers by trial index: ``miracle tiers DATASET``. Entry point :func:`run`."""

from stages.tiers.config import TiersConfig
from stages.tiers.run import TiersResult, run

__all__ = ["TiersConfig", "TiersResult", "run"]
