"""The verify stage: re-hash and re-validate a dataset and scan it for personal data.

Building blocks for other artifacts (the handoff bundle): :func:`scan_text_for_personal_data`,
:func:`scan_file_names`, :func:`verify_dataset`, and :func:`stages.verify.texts.mcap_texts`.
"""

from __future__ import annotations

from stages.verify.config import VerifyConfig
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
