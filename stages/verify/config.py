"""The verify stage's configuration."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from miracle_reader.fixity import CHECKSUMS

from stages.verify.errors import VerifyConfigError

__all__ = ["VerifyConfig"]

_MANIFEST = "manifest.json"  # stages.common.io.episode_io.MANIFEST_NAME (not imported: it loads mcap)


@dataclass(frozen=True)
class VerifyConfig:
    """``miracle verify DATASET``: ``dataset`` is a folder written by ``miracle ingest`` (has
    ``manifest.json``) or a bundle written by ``miracle handoff`` (has ``manifest-sha256.txt``); any other
    folder is refused here, before a file below it is read."""

    dataset: Path = field(
        metadata={"help": "dataset folder (has manifest.json)", "positional": True, "flag": "DATASET"}
    )
    progress: bool = field(default=True, metadata={"help": "no progress bar"})

    def __post_init__(self) -> None:
        object.__setattr__(self, "dataset", Path(self.dataset))
        if not self.dataset.is_dir():
            msg = f"{self.dataset}: not a folder; pass the dataset folder `miracle ingest --out` wrote"
            raise VerifyConfigError(msg)
        if not any((self.dataset / name).is_file() for name in (_MANIFEST, CHECKSUMS)):
            msg = (
                f"{self.dataset}: neither a dataset nor a bundle (no {_MANIFEST}, no {CHECKSUMS}); pass the "
                "folder `miracle ingest --out` or `miracle handoff --out` wrote"
            )
            raise VerifyConfigError(msg)
