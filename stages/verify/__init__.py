"""The verify stage: re-hash and re-validate a dataset and scan it for personal data.

Building blocks for other artifacts (the handoff bundle): :func:`scan_text_for_personal_data`,
:func:`scan_file_names`, :func:`verify_dataset`, and :func:`stages.verify.texts.mcap_texts`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from stages.common.lazy import lazy_exports
from stages.verify.config import VerifyConfig

if TYPE_CHECKING:  # loaded on first use (stages/common/lazy.py): the config imports cheaply
    from stages.verify.dataset import VerifyResult, scan_file_names, verify_dataset
    from stages.verify.run import run
    from stages.verify.scan import scan_text_for_personal_data

__all__ = [
    "VerifyConfig",
    "VerifyResult",
    "run",
    "scan_file_names",
    "scan_text_for_personal_data",
    "verify_dataset",
]
lazy_exports(
    __name__,
    {
        "VerifyResult": "stages.verify.dataset",
        "run": "stages.verify.run",
        "scan_file_names": "stages.verify.dataset",
        "scan_text_for_personal_data": "stages.verify.scan",
        "verify_dataset": "stages.verify.dataset",
    },
)
