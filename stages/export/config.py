"""The export stage's configuration."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from schemas.errors import ConfigError

__all__ = ["ExportConfig"]


@dataclass(frozen=True)
class ExportConfig:
    """Export the run in ``run`` as a policy artifact in ``out`` (a folder of its own)."""

    run: Path = field(
        metadata={"help": "run folder written by `miracle train`", "positional": True, "flag": "run"}
    )
    out: Path = field(metadata={"help": "policy folder"})

    def __post_init__(self) -> None:
        object.__setattr__(self, "run", Path(self.run))
        object.__setattr__(self, "out", Path(self.out))
        if self.out.resolve() == self.run.resolve():
            raise ConfigError(f"--out {self.out}: the policy needs its own folder, not the run folder")
