"""A trained BC model survives its arrays (``RUN/bc.npz``): the same NLL, and a clear error on a misfit."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from stages.common.nav.mdp import Grid
from stages.common.nav.reward_features import FeatureSpec
from stages.train.bc import bc_arrays, load_bc, train_bc
from stages.train.errors import CheckpointError
from stages.train.kinds import encode_for
from stages.train.synthetic import synthetic_demos


@pytest.mark.parametrize("kind", ["sightings", "circle"])
def test_bc_arrays_round_trip(kind: str) -> None:
    grid = Grid((6.0, 6.0), 0.6)
    demos = synthetic_demos(np.random.default_rng(0), 6, grid)
    spec = replace(FeatureSpec(kind=kind), seconds_per_step=0.3)
    data = encode_for(demos, grid, spec, 24)
    model, _ = train_bc(demos, data, hidden=(8, 8), epochs=2, lr=1e-2, seed=1, progress=False)
    back = load_bc(bc_arrays(model), data, (8, 8), "bc.npz")
    np.testing.assert_array_equal(back.episode_nll(data, demos), model.episode_nll(data, demos))
    arrays = bc_arrays(model)
    first = sorted(arrays)[0]
    arrays[first] = np.zeros((3, 3), dtype=np.float32)
    with pytest.raises(CheckpointError, match=r"bc\.npz: BC weights do not fit"):
        load_bc(arrays, data, (8, 8), "bc.npz")
    with pytest.raises(CheckpointError, match=r"bc\.npz: BC weights"):
        load_bc(bc_arrays(model), data, (16, 8), "bc.npz")
