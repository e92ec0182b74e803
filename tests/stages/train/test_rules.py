"""The hand-written rules' targets from the sightings seen so far, and their fitted reward's shape."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from stages.common.nav.mdp import Grid
from stages.common.nav.observation import Sightings
from stages.common.nav.reward import SightingSpec
from stages.train.rules import RULES, RuleModel, rule_targets
from stages.train.sightdata import encode_sightings
from stages.train.synthetic import synthetic_demos


def _circle(centre: tuple[float, float], radius: float, fly: int, n: int = 40) -> Sightings:
    t = np.linspace(0.0, 6.0, n)
    xy = np.asarray(centre) + radius * np.c_[np.cos(t), np.sin(t)]
    return Sightings(t, xy, np.full(n, fly), np.ones(n, dtype=bool), n_flies=2)


def test_targets_per_rule_and_fly() -> None:
    seen = _circle((2.0, 1.0), 1.0, 0)
    here = np.array([-2.0, 1.0])
    out, ok = rule_targets(seen, 6.0, here, np.array([2.1, 0.9]), 2)
    np.testing.assert_allclose(out["circle_fit"][0], [2.0, 1.0], atol=1e-6)
    np.testing.assert_allclose(out["near"][0], [1.0, 1.0], atol=1e-6)  # the circle's point nearest me
    np.testing.assert_allclose(out["first"][0], seen.xy[0])
    np.testing.assert_allclose(out["latest"][0], seen.xy[-1])
    np.testing.assert_allclose(out["oracle_goal"][0], [2.1, 0.9])
    assert all(ok[r].tolist() == [True, False] for r in RULES)  # fly 1 seen nothing: no target
    later, _ = rule_targets(seen, 2.0, here, None, 2)  # nothing after the query time
    np.testing.assert_allclose(later["latest"][0], seen.xy[seen.t <= 2.0][-1])
    empty, ok_empty = rule_targets(seen.until(-1.0), -1.0, here, None, 2)
    assert all(ok_empty[r][0] and np.allclose(empty[r][0], 0.0) for r in RULES)  # the room's centre


def test_rule_exit_reward_falls_with_distance_to_the_nearest_target() -> None:
    grid = Grid((10.0, 10.0), 0.5)
    demo = synthetic_demos(np.random.default_rng(0), 1, grid)[0]
    data = encode_sightings([demo], grid, SightingSpec(), 0.3, 8)
    model = RuleModel("circle_fit")
    with torch.no_grad():
        model.slope.fill_(2.0)
    r, e = model.key_maps(data, torch.tensor([data.cue_base[0, -1]]))
    assert float(r.abs().max()) == 0.0
    target = data.targets["circle_fit"][data.cue_base[0, -1], 0].numpy()
    dist = np.linalg.norm(grid.centres() - target, axis=1)
    np.testing.assert_allclose(e.detach().numpy().reshape(-1), -2.0 * dist, atol=1e-9)
    with pytest.raises(ValueError, match="rule"):
        RuleModel("nope")
