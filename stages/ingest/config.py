"""The ingest stage's configuration."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from stages.common.io.folders import require_apart
from stages.common.runner.executor import EXECUTORS
from stages.ingest.errors import IngestConfigError

__all__ = ["IngestConfig"]


@dataclass(frozen=True)
class IngestConfig:
    """What ``miracle ingest RAW --out DATASET --key KEY`` does.

    ``key`` is the pseudonym key file (must exist unless ``new_key``; never inside ``out``); ``truth`` an
    optional simulator ground truth (``miracle simulate --truth-out``); ``k`` the k-anonymity of the
    quasi-identifiers; ``age_band_years`` the width of the age bands before generalisation;
    ``goal_tolerance_m`` how closely ``trial_results.distance`` must match a goal to resolve it; ``add``
    adds RAW's new sessions to the existing dataset in ``out`` (``stages.ingest.append``). Fields with a
    ``help`` are ``miracle ingest`` options (``pipeline.options``).
    """

    raw: Path = field(metadata={"help": "DeFINE study folder (read-only)", "positional": True, "flag": "RAW"})
    out: Path = field(metadata={"help": "output dataset folder", "metavar": "DATASET"})
    key: Path = field(
        metadata={
            "help": "pseudonym key file (secret; must lie outside DATASET; never written into it)",
            "metavar": "FILE",
        }
    )
    new_key: bool = field(
        default=False, metadata={"help": "create the key file (mode 0600) if it does not exist"}
    )
    truth: Path | None = field(
        default=None,
        metadata={"help": "simulator ground truth (miracle simulate --truth-out)", "metavar": "FILE"},
    )
    executor: str = field(
        default="local", metadata={"help": "where sessions are processed", "choices": EXECUTORS}
    )
    workers: int = field(default=1, metadata={"help": "parallel workers", "metavar": "N"})
    k: int = field(default=3, metadata={"help": "k-anonymity of age band, gender, degree"})
    age_band_years: int = field(
        default=10, metadata={"help": "age band width", "flag": "--age-band", "metavar": "YEARS"}
    )
    goal_tolerance_m: float = 0.25
    progress: bool = field(default=True, metadata={"help": "no progress bar"})
    add: bool = field(
        default=False,
        metadata={
            "help": "add RAW's new sessions to the existing DATASET (same key): earlier files stay unchanged"
        },
    )

    def __post_init__(self) -> None:
        for name in ("raw", "out", "key"):
            object.__setattr__(self, name, Path(getattr(self, name)))
        if self.truth is not None:
            object.__setattr__(self, "truth", Path(self.truth))
        if self.executor not in EXECUTORS:
            msg = f"--executor {self.executor!r}: use one of {', '.join(EXECUTORS)}"
            raise IngestConfigError(msg)
        if not 1 <= self.workers <= 256:
            msg = f"--workers {self.workers}: must be between 1 and 256"
            raise IngestConfigError(msg)
        if not 1 <= self.k <= 1000:
            msg = f"--k {self.k}: k-anonymity must be between 1 and 1000"
            raise IngestConfigError(msg)
        if not 1 <= self.age_band_years <= 100:
            msg = f"--age-band {self.age_band_years}: band width must be 1-100 years"
            raise IngestConfigError(msg)
        if not 0.0 < self.goal_tolerance_m <= 5.0:
            msg = f"goal tolerance {self.goal_tolerance_m} m: must be in (0, 5]"
            raise IngestConfigError(msg)
        require_apart(
            self.out,
            self.raw,
            what="RAW",
            advice="the raw folder is never written to: choose an output folder outside it",
            error=IngestConfigError,
        )
