"""The versioned policy artifact: ``miracle export RUN --out POLICY``. Entry point :func:`run`;
:func:`export_policy` is the same without the lock and the load-back check (tests use it)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from stages.common.lazy import lazy_exports
from stages.export.config import ExportConfig

if TYPE_CHECKING:  # loaded on first use (stages/common/lazy.py): the config imports cheaply
    from stages.export.artifact import export_policy, policy_spec
    from stages.export.run import ExportResult, run

__all__ = ["ExportConfig", "ExportResult", "export_policy", "policy_spec", "run"]
lazy_exports(
    __name__,
    {
        "ExportResult": "stages.export.run",
        "export_policy": "stages.export.artifact",
        "policy_spec": "stages.export.artifact",
        "run": "stages.export.run",
    },
)
