"""The verify stage's configuration."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from miracle_reader.errors import ReaderError
from miracle_reader.verify import folder_kind

from stages.verify.errors import VerifyConfigError

__all__ = ["VerifyConfig"]


@dataclass(frozen=True)
class VerifyConfig:
    """``miracle verify DATASET``: ``dataset`` is a folder written by ``miracle ingest`` (has
    ``manifest.json``) or a bundle written by ``miracle handoff`` (has ``manifest-sha256.txt``); any other
    folder is refused here, before a file below it is read."""

    dataset: Path = field(
        metadata={"help": "dataset folder (has manifest.json)", "positional": True, "flag": "DATASET"}
    )
    progress: bool = field(default=True, metadata={"help": "no progress bar"})
    workers: int = field(
        default=1,
        metadata={"help": "processes checking episodes (the findings do not depend on it)", "metavar": "N"},
    )

    def __post_init__(self) -> None:
        object.__setattr__(self, "dataset", Path(self.dataset))
        if not 1 <= self.workers <= 256:
            raise VerifyConfigError(f"--workers {self.workers}: must be between 1 and 256")
        try:
            folder_kind(self.dataset)  # the reader's refusal: `python -m miracle_reader verify` says the same
        except ReaderError as err:
            raise VerifyConfigError(str(err)) from err
