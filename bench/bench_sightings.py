"""Sightings row: CPU seconds per epoch of the default reward (``--features sightings``: DeepSets over the
in-view sightings, one plan per decision epoch) against the circle-feature reward (``--features circle``,
the ablation row), both with the exact causal likelihood, on the same demonstrations as the ``train`` rows
(``bench.bench_train``: 96 synthetic walkers for training, 32 held out, 20 x 20 grid, horizon 48, one
thread, ``EPOCHS`` epochs each, Adam at the default lr 3e-3); target: a sightings epoch at most 3x a
circle-feature epoch. The note gives both held-out NLLs per move and the fitted rules' (``stages.train.
rules``, fitted on the same training demos): the walkers head for the circle centre, the circle
features' own input, so this is the circle kind's home ground. No peer environment is needed.
"""

from __future__ import annotations

import time
from dataclasses import replace

from bench.bench_train import EPOCHS, HORIZON, ROOT, _data, _ours
from bench.rows import Row


def _rules(grid, train, test, spec) -> dict[str, float]:  # type: ignore[no-untyped-def]
    """Held-out NLL per move of every rule fitted on ``train`` (the run's rule settings)."""
    from stages.train.fit import FitSettings, nll_per_move  # noqa: PLC0415
    from stages.train.jobs import fit_rules  # noqa: PLC0415
    from stages.train.kinds import encode_rules  # noqa: PLC0415

    data, held = encode_rules(train, grid, spec, HORIZON), encode_rules(test, grid, spec, HORIZON)
    fit = FitSettings(epochs=1, lr=3e-3, cost_lr=5e-2, batch_size=16, horizon=HORIZON, seed=0)
    models, _ = fit_rules(data, None, fit)
    return {name: nll_per_move(m, held) for name, m in models.items()}


def run() -> list[Row]:
    out = ROOT / "out" / "bench"
    out.mkdir(parents=True, exist_ok=True)
    grid, train, test, spec = _data(out / "train_bench_demos.npz")
    causal = replace(spec, stimulus="causal")
    start = time.process_time()
    circle_epoch, circle_nll = _ours(grid, train, test, replace(causal, kind="circle"), "causal", lr=3e-3)
    sight_epoch, sight_nll = _ours(grid, train, test, replace(causal, kind="sightings"), "causal", lr=3e-3)
    rules = _rules(grid, train, test, replace(causal, kind="sightings"))
    best = min(rules, key=rules.__getitem__)
    note = (
        f"{EPOCHS} epochs each, 96 train / 32 held-out walkers; held-out NLL/move sightings {sight_nll:.3f}, "
        f"circle {circle_nll:.3f}, best fitted rule {best} {rules[best]:.3f} (uniform 2.197); "
        f"{time.process_time() - start:.0f} CPU s in all"
    )
    return [
        Row(
            "sightings",
            "sightings epoch vs circle-feature epoch (CPU s)",
            "s",
            sight_epoch,
            "ours, --features circle",
            circle_epoch,
            higher_is_better=False,
            target=1 / 3,
            note=note,
        )
    ]
