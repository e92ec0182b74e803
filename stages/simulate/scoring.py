"""DeFINE's end-of-trial results (moved to :mod:`stages.common.define.scoring`, shared with collect)."""

from __future__ import annotations

from stages.common.define.scoring import final_distance, legacy_score, release_score

__all__ = ["final_distance", "legacy_score", "release_score"]
