"""The tiers stage's configuration."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from stages.common.io.splits import DEFAULT_FOLDS
from stages.tiers.errors import TiersConfigError

__all__ = ["TIER_BY", "TiersConfig", "parse_edges"]

#: ``index``: by trial number (tier 1 = the latest trials); ``quality``: by the episode's score (tier 1 =
#: the best episodes).
TIER_BY = ("index", "quality")


def parse_edges(text: str) -> tuple[int, ...]:
    """``--edges 10,20`` -> ``(10, 20)``."""
    try:
        return tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError as err:
        raise ValueError(f"{text!r}: give trial numbers separated by commas, e.g. 10,20") from err


@dataclass(frozen=True)
class TiersConfig:
    """Split ``dataset``'s episodes into curriculum tiers by trial number or, ``tier_by="quality"``, by
    score (``count`` equal-count bins, tier 1 = the highest scores; ``stages.tiers.assign``).

    ``edges`` (ascending trial numbers) close the bins from below: trials ``<= edges[0]`` form the earliest
    bin, then ``<= edges[1]``, ... and the rest the last. Without ``edges``, ``count`` bins of equal width
    over trials ``1..max``. Tier 1 is always the latest bin (the paper trains on the latest, best trials
    first). ``folds`` participant folds go to ``splits.json`` (:mod:`stages.common.io.splits_file`).
    Fields with a ``help`` are ``miracle tiers`` options (``pipeline.options``).
    """

    dataset: Path = field(
        metadata={"help": "dataset folder written by `miracle ingest`", "positional": True, "flag": "dataset"}
    )
    tier_by: str = field(
        default="index",
        metadata={
            "help": "index: by trial number (tier 1 = latest trials); quality: by score (tier 1 = best)",
            "choices": TIER_BY,
        },
    )
    count: int = field(
        default=3, metadata={"help": "equal-width bins over the trial numbers", "group": "bins"}
    )
    edges: tuple[int, ...] = field(
        default=(),
        metadata={
            "help": "upper trial numbers of the earlier bins: 10,20",
            "parse": parse_edges,
            "group": "bins",
        },
    )
    folds: int = field(
        default=DEFAULT_FOLDS,
        metadata={"help": "participant folds of splits.json (fewer when there are fewer participants)"},
    )
    workers: int = field(default=2, metadata={"help": "processes reading episodes"})
    progress: bool = field(default=True, metadata={"help": "no progress bar"})

    def __post_init__(self) -> None:
        object.__setattr__(self, "dataset", Path(self.dataset))
        object.__setattr__(self, "edges", tuple(int(e) for e in self.edges))
        if not 1 <= self.count <= 100:
            raise TiersConfigError(f"--count {self.count}: must be between 1 and 100 tiers")
        if any(b <= a for a, b in zip(self.edges, self.edges[1:], strict=False)) or any(
            e < 1 for e in self.edges
        ):
            raise TiersConfigError(
                f"--edges {','.join(map(str, self.edges))}: must be ascending trial numbers >= 1"
            )
        if self.tier_by not in TIER_BY:
            raise TiersConfigError(f"--tier-by {self.tier_by!r}: use one of {', '.join(TIER_BY)}")
        if self.tier_by == "quality" and self.edges:
            msg = "--edges are trial numbers: with --tier-by quality give --count (equal-count score bins)"
            raise TiersConfigError(msg)
        if not 2 <= self.folds <= 100:
            raise TiersConfigError(f"--folds {self.folds}: must be between 2 and 100")
        if self.workers < 1:
            raise TiersConfigError(f"--workers {self.workers}: must be at least 1")

    @property
    def n_tiers(self) -> int:
        return len(self.edges) + 1 if self.edges else self.count
