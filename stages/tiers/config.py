"""The tiers stage's configuration."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from stages.tiers.errors import TiersConfigError

__all__ = ["TiersConfig"]


@dataclass(frozen=True)
class TiersConfig:
    """Split ``dataset``'s episodes into curriculum tiers by trial number.

    ``edges`` (ascending trial numbers) close the bins from below: trials ``<= edges[0]`` form the earliest
    bin, then ``<= edges[1]``, ... and the rest the last. Without ``edges``, ``count`` bins of equal width
    over trials ``1..max``. Tier 1 is always the latest bin (the paper trains on the latest, best trials
    first).
    """

    dataset: Path
    count: int = 3
    edges: tuple[int, ...] = ()
    workers: int = 2
    progress: bool = True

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
        if self.workers < 1:
            raise TiersConfigError(f"--workers {self.workers}: must be at least 1")

    @property
    def n_tiers(self) -> int:
        return len(self.edges) + 1 if self.edges else self.count
