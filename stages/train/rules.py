"""Hand-written rules as fitted models: each rule's target point inside the same soft planner.

A rule names, at each decision epoch, a target point per fly from the in-view sightings so far (the same
stream the learned reward reads; the observer's own position for ``near``):

- ``circle_fit``: the Kasa circle centre of the fly's sightings (``stages.common.nav.belief``; the running
  mean until the arc pins a circle) - DeFINE's instruction and the ``centre`` simulated strategy;
- ``running_mean``: the mean of the sightings; ``latest``: the last sighting; ``first``: the first
  sighting (anchoring);
- ``near``: the point of the fitted circle nearest the observer (centre plus the mean sighting distance
  toward the observer): stopping on the near side of the fly's path;
- ``oracle_goal``: the true goal (a reference, given the answer).

Before anything is seen the target is the room's centre. The rule's reward is ``r(s) = 0`` and
``e(s) = logsumexp_f (bias - slope * |s - target_f|)`` (metres, over the flies with a target), with move
costs per metre as the learned model's: four scalars, fitted by the same causal likelihood on the
training folds (``stages.train.fit``) and scored like IRL.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from stages.common.nav.belief import CueSpec, cue_at, observe
from stages.common.nav.observation import Sightings
from stages.train.errors import CheckpointError
from stages.train.model import INIT_COST_PER_M, costs_for

__all__ = ["RULES", "RuleModel", "rule_targets"]

RULES = ("circle_fit", "running_mean", "latest", "near", "first", "oracle_goal")


def rule_targets(
    seen: Sightings, now: float, here: np.ndarray, goal: np.ndarray | None, n_flies: int
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Per rule, target points ``(F, 2)`` and which flies have one ``(F,)`` at ``now`` (module doc)."""
    out = {r: np.zeros((n_flies, 2)) for r in RULES}
    ok = {r: np.zeros(n_flies, dtype=bool) for r in RULES}
    upto = seen.until(now)
    for f in range(n_flies):
        pick = upto.fly == f
        if not pick.any():
            continue
        t, xy = upto.t[pick], upto.xy[pick]
        cue = cue_at(observe(t, xy), now, CueSpec())
        centre = cue.point("centre")[0]
        radius = float(np.mean(np.linalg.norm(xy - centre, axis=1)))
        away = np.asarray(here, dtype=np.float64) - centre
        norm = float(np.linalg.norm(away))
        near = centre + (radius * away / norm if norm > 1e-9 else 0.0)
        for name, point in (
            ("circle_fit", centre),
            ("running_mean", cue.point("mean")[0]),
            ("latest", xy[-1]),
            ("first", xy[0]),
            ("near", near),
        ):
            out[name][f], ok[name][f] = point, True
    if goal is not None:
        out["oracle_goal"][0], ok["oracle_goal"][0] = goal, True
    for r in RULES:
        if not ok[r].any():  # nothing seen yet: the room's centre
            out[r][0], ok[r][0] = 0.0, True
    return out, ok


class RuleModel(nn.Module):
    """One rule's four scalars: exit ``slope`` per metre, exit ``bias``, move costs per metre."""

    def __init__(self, rule: str) -> None:
        super().__init__()
        if rule not in RULES:
            raise ValueError(f"rule {rule!r}: use one of {', '.join(RULES)}")
        self.rule = rule
        self.slope = nn.Parameter(torch.tensor(1.0, dtype=torch.float64))
        self.bias = nn.Parameter(torch.tensor(0.0, dtype=torch.float64))
        self.type_cost = nn.Parameter(torch.full((2,), INIT_COST_PER_M, dtype=torch.float64))

    def network_parameters(self) -> list[nn.Parameter]:
        return [self.slope, self.bias]

    def plan_costs(self, data: object, base: torch.Tensor) -> torch.Tensor:
        return costs_for(self.type_cost, data.plan_cell_m(base))  # type: ignore[attr-defined]

    def key_maps(self, data: object, base: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """``r, e (K, ny, nx)`` of plans ``base`` of a :class:`~stages.train.sightdata.SightTensors`."""
        d = data  # SightTensors
        target = d.targets[self.rule][base]  # type: ignore[attr-defined]  # (K, F, 2)
        ok = d.target_ok[self.rule][base]  # type: ignore[attr-defined]
        centres = d.centres[d.plan_room[base]]  # type: ignore[attr-defined]  # (K, S, 2)
        dist = torch.linalg.norm(centres[:, None, :, :] - target[:, :, None, :], dim=-1)  # (K, F, S)
        score = (self.bias - self.slope * dist).masked_fill(~ok[:, :, None], float("-inf"))
        e = torch.logsumexp(score, dim=1)
        shape = (base.shape[0], d.grid.ny, d.grid.nx)  # type: ignore[attr-defined]
        return torch.zeros(shape, dtype=torch.float64), e.reshape(shape)

    def to_arrays(self) -> dict[str, np.ndarray]:
        return {
            "slope": self.slope.detach().numpy().reshape(1).copy(),
            "bias": self.bias.detach().numpy().reshape(1).copy(),
            "type_cost": self.type_cost.detach().numpy().copy(),
        }

    def load_arrays(self, arrays: dict[str, np.ndarray], where: str) -> None:
        try:
            with torch.no_grad():
                self.slope.copy_(torch.as_tensor(arrays["slope"]).reshape(()))
                self.bias.copy_(torch.as_tensor(arrays["bias"]).reshape(()))
                self.type_cost.copy_(torch.as_tensor(arrays["type_cost"]))
        except (KeyError, RuntimeError) as err:
            raise CheckpointError(f"{where}: not the weights of rule {self.rule} ({err})") from err
