"""Which goal was active: recovered from ``trial_results.distance`` and the trial's last position.

DeFINE logs the distance ``D`` from the final position to the active goal (to the nearest goal in
training) but not the goal. With ``d_i`` the distance from the last kept position to goal ``i``, the best
goal minimises ``e_i = |d_i - D|``; it is accepted (``distance_match``) when ``e_best <= tol`` and every
other ``e_i > tol``; several within ``tol`` is ``ambiguous``; none, or no ``D``, is ``unresolved``. A
single goal needs no evidence (``single_goal``; the error is still reported when ``D`` is known).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["GoalResolution", "resolve_goal"]


@dataclass(frozen=True)
class GoalResolution:
    """The outcome: ``index`` into the goals (0-based) or None, the method and ``e_best`` in metres."""

    index: int | None
    method: str
    error_m: float | None

    def goal(self, goals: Sequence[tuple[float, float]]) -> tuple[float, float] | None:
        """The resolved goal's ``(x, y)``, or None."""
        return None if self.index is None else goals[self.index]


def resolve_goal(
    goals: Sequence[tuple[float, float]],
    last_xy: tuple[float, float],
    distance: float | None,
    tolerance_m: float,
) -> GoalResolution:
    """Resolve the active goal (see the module docstring)."""
    errors = None
    if distance is not None and math.isfinite(distance):
        errors = [abs(math.hypot(last_xy[0] - g[0], last_xy[1] - g[1]) - distance) for g in goals]
    if len(goals) == 1:
        return GoalResolution(0, "single_goal", None if errors is None else round(errors[0], 6))
    if errors is None:
        return GoalResolution(None, "unresolved", None)
    best = min(range(len(goals)), key=errors.__getitem__)
    error = round(errors[best], 6)
    close = sum(1 for e in errors if e <= tolerance_m)
    if close == 0:
        return GoalResolution(None, "unresolved", error)
    if close > 1:
        return GoalResolution(None, "ambiguous", error)
    return GoalResolution(best, "distance_match", error)
