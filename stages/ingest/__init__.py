"""The ingest stage: raw DeFINE logs -> anonymised MCAP episodes, a manifest and a report."""

from __future__ import annotations

from typing import TYPE_CHECKING

from stages.common.lazy import lazy_exports
from stages.ingest.config import IngestConfig

if TYPE_CHECKING:  # loaded on first use (stages/common/lazy.py): the config imports cheaply
    from stages.ingest.report import IngestResult
    from stages.ingest.run import run

__all__ = ["IngestConfig", "IngestResult", "run"]
lazy_exports(__name__, {"IngestResult": "stages.ingest.report", "run": "stages.ingest.run"})
