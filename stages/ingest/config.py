"""The ingest stage's configuration."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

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
    adds RAW's new sessions to the existing dataset in ``out`` (``stages.ingest.append``).
    """

    raw: Path
    out: Path
    key: Path
    new_key: bool = False
    truth: Path | None = None
    executor: str = "local"
    workers: int = 1
    k: int = 3
    age_band_years: int = 10
    goal_tolerance_m: float = 0.25
    progress: bool = True
    add: bool = False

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
        raw, out = self.raw.resolve(), self.out.resolve()
        if out == raw or out.is_relative_to(raw) or raw.is_relative_to(out):
            msg = (
                f"--out {self.out} and RAW {self.raw} overlap; the raw folder is never written to: "
                "choose an output folder outside it"
            )
            raise IngestConfigError(msg)
