"""The sightings reward reads the sightings themselves: no estimator on its path, symmetric in sightings and
flies, sensitive to each sighting, blind to out-of-view positions and to later samples; exact gradient."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import numpy as np
import pytest
import torch

from stages.common.nav.mdp import Grid
from stages.common.nav.observation import Sightings
from stages.common.nav.reward import SightingSpec, plan_inputs
from stages.train.causal import causal_nll, causal_surrogate
from stages.train.sightdata import encode_sightings
from stages.train.sightmodel import SightingsReward
from stages.train.synthetic import synthetic_demos

GRID = Grid((8.0, 8.0), 0.4)
SPEC = SightingSpec(max_per_fly=8, rho_hidden=(16, 16))
ROOT = Path(__file__).resolve().parents[3]


def _maps(model: SightingsReward, seen: Sightings, now: float = 5.0) -> np.ndarray:
    """``r + e`` of one plan from ``seen`` (through the training tensors)."""
    demo = synthetic_demos(np.random.default_rng(0), 1, GRID)[0]
    demo = dataclasses.replace(demo, sightings=seen, t0=now)
    data = encode_sightings([demo], GRID, SPEC, 0.3, 4)
    with torch.no_grad():
        r, e = model.key_maps(data, torch.tensor([0]))
    return (r + e).numpy()[0]


def _seen(xy: np.ndarray, fly: np.ndarray | None = None, n_flies: int = 1) -> Sightings:
    n = len(xy)
    fly = np.zeros(n, dtype=np.int64) if fly is None else fly
    return Sightings(np.linspace(0.0, 4.0, n), xy, fly, np.ones(n, dtype=bool), n_flies)


def _untrained(seed: int) -> SightingsReward:
    """A model whose output layers are random (a fresh one starts flat: r = e = 0)."""
    model = SightingsReward(SPEC, seed=seed)
    gen = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for name in ("rho", "wall"):
            last = model.nets[name].linears[-1]
            last.weight.copy_(torch.randn(last.weight.shape, generator=gen))
    return model


def test_a_fresh_model_starts_from_a_flat_reward() -> None:
    demo = synthetic_demos(np.random.default_rng(0), 1, GRID)[0]
    data = encode_sightings([demo], GRID, SPEC, 0.3, 4)
    r, e = SightingsReward(SPEC, seed=4).key_maps(data, torch.tensor([0]))
    assert float(r.detach().abs().max()) == 0.0 and float(e.detach().abs().max()) == 0.0


@pytest.fixture(scope="module")
def model() -> SightingsReward:
    return _untrained(4)


def test_no_hand_written_estimator_is_imported_on_the_sightings_path() -> None:
    for rel in ("stages/common/nav/reward.py", "stages/train/sightmodel.py"):
        tree = ast.parse((ROOT / rel).read_text())
        names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        names |= {n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        assert not any(x.endswith(("nav.belief", "train.rules", "nav.reward_features")) for x in names), (
            rel,
            names,
        )


def test_reward_is_invariant_to_permuting_sightings_and_changes_when_one_moves(
    model: SightingsReward,
) -> None:
    rng = np.random.default_rng(1)
    xy = rng.uniform(-3, 3, (6, 2))
    demo = dataclasses.replace(
        synthetic_demos(np.random.default_rng(0), 1, GRID)[0], sightings=_seen(xy), t0=5.0
    )
    data = encode_sightings([demo], GRID, SPEC, 0.3, 4)
    perm = torch.as_tensor(rng.permutation(SPEC.max_per_fly))
    shuffled = dataclasses.replace(
        data, rows=data.rows[:, :, perm], tf=data.tf[:, :, perm], mask=data.mask[:, :, perm]
    )
    with torch.no_grad():
        a, b = model.key_maps(data, torch.tensor([0])), model.key_maps(shuffled, torch.tensor([0]))
    for x, y in zip(a, b, strict=True):
        np.testing.assert_allclose(x.numpy(), y.numpy(), rtol=1e-5, atol=1e-5)
    base = _maps(model, _seen(xy))
    moved = xy.copy()
    moved[2] += [1.5, -1.0]
    assert np.abs(_maps(model, _seen(moved)) - base).max() > 1e-4
    assert np.array_equal(_maps(model, _seen(xy)), base)  # deterministic


def test_reward_is_symmetric_in_the_flies(model: SightingsReward) -> None:
    rng = np.random.default_rng(2)
    xy = rng.uniform(-3, 3, (8, 2))
    fly = np.array([0, 1] * 4)
    a = _maps(model, _seen(xy, fly, 2))
    b = _maps(model, _seen(xy, 1 - fly, 2))
    np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-6)


def test_out_of_view_positions_and_later_samples_never_reach_the_inputs() -> None:
    t = np.linspace(0.0, 6.0, 7)
    xy = np.arange(14.0).reshape(7, 2) / 4
    seen = Sightings(t, xy, np.zeros(7, dtype=np.int64), np.array([1, 1, 0, 1, 1, 1, 1], bool)).seen()
    other = xy.copy()
    other[2] = [-3.0, -3.0]  # the out-of-view sample
    other[6] = [3.0, 3.0]  # a later one
    seen2 = Sightings(t, other, np.zeros(7, dtype=np.int64), np.array([1, 1, 0, 1, 1, 1, 1], bool)).seen()
    a, b = plan_inputs(seen, 5.0, GRID, SPEC, 1), plan_inputs(seen2, 5.0, GRID, SPEC, 1)
    for x, y in zip(dataclasses.astuple(a), dataclasses.astuple(b), strict=True):
        assert np.array_equal(x, y)
    assert a.mask.sum() == 5  # 0, 1, 3, 4, 5 s: in view and not later than 5 s


def test_surrogate_gradient_is_the_causal_nll_gradient() -> None:
    demos = [d for d in synthetic_demos(np.random.default_rng(1), 10, GRID) if d.n_moves < 16][:4]
    data = encode_sightings(demos, GRID, SPEC, 0.3, 16)
    model = _untrained(3)
    with torch.no_grad():
        model.type_cost.copy_(torch.tensor([-0.6, -2.2], dtype=torch.float64))
    idx = torch.arange(len(demos))
    assert int(data.cue_base.max()) + 1 > len(demos)  # several decision epochs per episode
    exact = causal_nll(model, data, idx)
    grads = torch.autograd.grad(exact.sum(), list(model.parameters()))
    value, surrogate = causal_surrogate(model, data, idx)
    fast = torch.autograd.grad(surrogate, list(model.parameters()))
    np.testing.assert_allclose(value.numpy(), exact.detach().numpy(), rtol=1e-9)
    assert max(float(g.abs().max()) for g in grads) > 1e-3
    for g, f in zip(grads, fast, strict=True):
        np.testing.assert_allclose(f.numpy(), g.numpy(), rtol=1e-4, atol=1e-6)


def test_rooms_of_different_sizes_train_together_with_costs_per_metre() -> None:
    small, large = Grid.for_room((6.0, 6.0)), Grid.for_room((12.0, 12.0))
    assert (small.nx, small.ny, large.nx, large.ny) == (20, 20, 20, 20)
    demos = synthetic_demos(np.random.default_rng(3), 3, small) + synthetic_demos(
        np.random.default_rng(4), 3, large
    )
    demos = [d for d in demos if d.n_moves < 30]
    data = encode_sightings(demos, small, SPEC, 0.3, 30)
    assert sorted(data.cell_m.tolist()) == [0.3, 0.6]
    model = SightingsReward(SPEC, seed=1)
    with torch.no_grad():
        model.type_cost.copy_(torch.tensor([-1.0, -1.0], dtype=torch.float64))
    base = torch.unique(data.cue_base)
    costs = model.plan_costs(data, base)
    per_m = costs[:, 0] / data.plan_cell_m(base)
    np.testing.assert_allclose(per_m.detach().numpy(), -1.0)  # one cost per metre in every room
    np.testing.assert_allclose((costs[:, 1] / costs[:, 0]).detach().numpy(), 2**0.5)
    nll = causal_nll(model, data, torch.arange(len(demos)))
    assert torch.all(torch.isfinite(nll)) and torch.all(nll > 0)
