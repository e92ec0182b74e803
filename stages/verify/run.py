"""``run(VerifyConfig) -> VerifyResult``: every check of :func:`stages.verify.dataset.verify_dataset`."""

from __future__ import annotations

from stages.verify.config import VerifyConfig
from stages.verify.dataset import VerifyResult, verify_dataset

__all__ = ["run"]


def run(config: VerifyConfig) -> VerifyResult:
    """Verify ``config.dataset``; the result lists every finding (none when the dataset is sound)."""
    return verify_dataset(config.dataset, progress=config.progress)
