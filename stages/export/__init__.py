"""The versioned policy artifact: ``miracle export RUN --out POLICY``. Entry point :func:`run`;
:func:`export_policy` is the same without the lock and the load-back check (tests use it)."""

from stages.export.artifact import export_policy, policy_spec
from stages.export.config import ExportConfig
from stages.export.run import ExportResult, run

__all__ = ["ExportConfig", "ExportResult", "export_policy", "policy_spec", "run"]
