"""``run(VerifyConfig) -> VerifyResult``: every check of :func:`stages.verify.dataset.verify_dataset`, or of
:func:`stages.verify.bundle.verify_bundle` for a handoff bundle (one with ``manifest-sha256.txt``)."""

from __future__ import annotations

from stages.verify.bundle import is_bundle, verify_bundle
from stages.verify.config import VerifyConfig
from stages.verify.dataset import VerifyResult, verify_dataset
from stages.verify.progress import bars

__all__ = ["run"]


def run(config: VerifyConfig) -> VerifyResult:
    """Verify ``config.dataset``; the result lists every finding (none when the dataset is sound)."""
    progress = bars(config.progress)
    if is_bundle(config.dataset):
        return verify_bundle(config.dataset, progress=progress, workers=config.workers)
    return verify_dataset(config.dataset, progress=progress, workers=config.workers)
