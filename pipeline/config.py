"""The pipeline's typed configuration: where each stage reads and writes.

Defaults put everything under ``out/`` of the current folder (``make`` runs from the repo root), matching
the Makefile: ``out/raw``, ``out/dataset``, ``out/run``, ``out/policy``, ``out/go1``, ``out/bundle``. The key
lives outside every artifact folder, in ``out/secrets/``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from schemas.errors import ConfigError

__all__ = ["PipelinePaths"]


@dataclass(frozen=True)
class PipelinePaths:
    """Artifact folders of one pipeline run."""

    out: Path = field(default_factory=lambda: Path("out"))
    raw: Path | None = None
    truth: Path | None = None
    dataset: Path | None = None
    run: Path | None = None
    policy: Path | None = None
    go1: Path | None = None
    bundle: Path | None = None
    key: Path | None = None

    def __post_init__(self) -> None:
        defaults = {
            "raw": "raw",
            "truth": "truth/ground_truth.json",
            "dataset": "dataset",
            "run": "run",
            "policy": "policy",
            "go1": "go1",
            "bundle": "bundle",
            "key": "secrets/pseudonym.key",
        }
        for name, rel in defaults.items():
            if getattr(self, name) is None:
                object.__setattr__(self, name, Path(self.out) / rel)
        artifacts = {n: getattr(self, n) for n in ("dataset", "run", "policy", "go1", "bundle")}
        key = Path(self.key).resolve()  # type: ignore[arg-type]
        for name, folder in artifacts.items():
            if key.is_relative_to(Path(folder).resolve()):
                msg = (
                    f"key {self.key} lies inside the {name} folder {folder}; "
                    "keep the key outside every artifact"
                )
                raise ConfigError(msg)
