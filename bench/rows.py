"""The row every benchmark returns."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Row:
    """One comparison: ``ours`` against ``peer`` in the same unit; ``ratio`` = ours / peer (higher is better
    when ``higher_is_better``); ``target`` is the ratio the project promises, if any."""

    bench: str
    metric: str
    unit: str
    ours: float
    peer_name: str
    peer: float
    higher_is_better: bool = True
    target: float | None = None
    note: str = ""

    @property
    def ratio(self) -> float:
        if self.peer == 0:
            return float("inf")
        return self.ours / self.peer if self.higher_is_better else self.peer / self.ours

    @property
    def meets_target(self) -> bool | None:
        return None if self.target is None else self.ratio >= self.target
