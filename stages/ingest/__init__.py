"""The ingest stage: raw DeFINE logs -> anonymised MCAP episodes, a manifest and a report."""

from __future__ import annotations

from stages.ingest.config import IngestConfig
from stages.ingest.report import IngestResult
from stages.ingest.run import run

__all__ = ["IngestConfig", "IngestResult", "run"]
