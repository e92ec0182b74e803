"""The causal loss: its fast gradient (signed visitations) equals autograd's through the value iteration."""

from __future__ import annotations

import numpy as np
import torch

from stages.common.nav.mdp import Grid
from stages.common.nav.reward_features import FeatureSpec
from stages.train.causal import batch_keys, causal_nll, causal_surrogate
from stages.train.data import encode
from stages.train.model import RewardModel
from stages.train.synthetic import synthetic_demos

GRID = Grid((10.0, 10.0), 0.5)


def test_surrogate_gradient_is_the_causal_nll_gradient() -> None:
    demos = [d for d in synthetic_demos(np.random.default_rng(1), 12, GRID) if d.n_moves < 20][:6]
    spec = FeatureSpec(kind="full", seconds_per_step=0.3)
    data = encode(demos, GRID, spec, 20)
    model = RewardModel(spec, (8, 8), seed=3)
    with torch.no_grad():
        model.type_cost.copy_(torch.tensor([-0.3, -1.1], dtype=torch.float64))
    idx = torch.arange(len(demos))
    keys, _ = batch_keys(data, idx)
    assert int(keys.max()) + 1 > len(demos)  # the cue changes within episodes: several plans each
    exact = causal_nll(model, data, idx)
    grads = torch.autograd.grad(exact.sum(), list(model.parameters()))
    value, surrogate = causal_surrogate(model, data, idx)
    fast = torch.autograd.grad(surrogate, list(model.parameters()))
    np.testing.assert_allclose(value.numpy(), exact.detach().numpy(), rtol=1e-9)
    for g, f in zip(grads, fast, strict=True):
        np.testing.assert_allclose(f.numpy(), g.numpy(), rtol=1e-4, atol=1e-6)
