"""``run(config)``: export a training run as a policy artifact, checked by loading it back."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from stages.common.io.lock import output_lock
from stages.common.nav.policy import Policy
from stages.export.artifact import export_policy
from stages.export.config import ExportConfig

__all__ = ["ExportResult", "run"]


@dataclass(frozen=True)
class ExportResult:
    policy_json: Path
    files: dict[str, str]


def run(config: ExportConfig) -> ExportResult:
    """Export ``config.run`` into ``config.out`` and prove the artifact loads with numpy alone."""
    with output_lock(config.out):
        path = export_policy(config.run, config.out)
        policy = Policy.load(config.out)
    return ExportResult(path, dict(policy.meta["files"]))
