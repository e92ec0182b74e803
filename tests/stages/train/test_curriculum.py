"""Training is deterministic for a seed, learns, and resumes from a stage checkpoint to the same weights."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from stages.common.nav.mdp import Grid
from stages.common.nav.reward_features import FeatureSpec
from stages.train.curriculum import curriculum_stages, train_order
from stages.train.data import encode
from stages.train.fit import FitSettings, episode_nll
from stages.train.model import RewardModel
from stages.train.synthetic import synthetic_demos

GRID = Grid((10.0, 10.0), 0.5)
SPEC = FeatureSpec(kind="full", seconds_per_step=0.4)


@pytest.fixture(scope="module")
def demos() -> list:
    return synthetic_demos(np.random.default_rng(5), 12, GRID)


def _train(demos: list, folder: Path, order: str = "best-first", epochs: int = 2):
    init = RewardModel(SPEC, (32, 32), seed=1)
    settings = FitSettings(epochs=epochs, lr=1e-3, cost_lr=5e-2, batch_size=8, horizon=40, seed=3)
    return train_order(
        order,
        demos,
        GRID,
        spec=SPEC,
        init=init,
        settings=settings,
        folder=folder,
        fingerprint="fp",
        progress=False,
    )


def test_orders() -> None:
    assert curriculum_stages("best-first", [3, 1, 2, 1]) == [(1,), (1, 2), (1, 2, 3)]
    assert curriculum_stages("worst-first", [1, 2, 3]) == [(3,), (2, 3), (1, 2, 3)]
    assert curriculum_stages("none", [1, 2, 3]) == [(1, 2, 3)]


def test_deterministic_and_resumable(demos: list, tmp_path: Path) -> None:
    a = _train(demos, tmp_path / "a")
    b = _train(demos, tmp_path / "b")
    wa, wb = a.model.to_arrays(), b.model.to_arrays()
    assert all(np.array_equal(wa[k], wb[k]) for k in wa)
    assert [s["tiers"] for s in a.stages] == [[1], [1, 2], [1, 2, 3]]
    # lose the last two stages: the rerun resumes stage 1 and retrains 2-3 to the very same weights
    for k in (2, 3):
        (tmp_path / "a" / f"stage_{k}.npz").unlink()
    c = _train(demos, tmp_path / "a")
    assert c.resumed == [1] and c.stages == a.stages
    wc = c.model.to_arrays()
    assert all(np.array_equal(wa[k], wc[k]) for k in wa)
    # a checkpoint of another configuration is not used
    d = _train(demos, tmp_path / "a", epochs=1)
    assert d.resumed == []


def test_training_lowers_the_nll(demos: list, tmp_path: Path) -> None:
    data = encode(demos, GRID, SPEC, 40)
    before = episode_nll(RewardModel(SPEC, (32, 32), seed=1), data).sum()
    after = episode_nll(_train(demos, tmp_path, order="none", epochs=15).model, data).sum()
    assert after < 0.6 * before
