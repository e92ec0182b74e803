"""The verify stage's configuration."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from stages.verify.errors import VerifyConfigError

__all__ = ["VerifyConfig"]


@dataclass(frozen=True)
class VerifyConfig:
    """``miracle verify DATASET``: ``dataset`` is a folder written by ``miracle ingest``."""

    dataset: Path = field(
        metadata={"help": "dataset folder (has manifest.json)", "positional": True, "flag": "DATASET"}
    )
    progress: bool = field(default=True, metadata={"help": "no progress bar"})

    def __post_init__(self) -> None:
        object.__setattr__(self, "dataset", Path(self.dataset))
        if not self.dataset.is_dir():
            msg = f"{self.dataset}: not a folder; pass the dataset folder `miracle ingest --out` wrote"
            raise VerifyConfigError(msg)
