"""Held-out scoring: one success function, the same decisions scored for every model, disjoint folds."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from stages.common.nav.mdp import Grid
from stages.common.nav.reward_features import FeatureSpec
from stages.train.bc import train_bc
from stages.train.cv import plan_folds
from stages.train.evaluate import MODELS, RULE_MODELS, EvalSettings, as_policy, causal_plans, evaluate
from stages.train.fit import FitSettings
from stages.train.jobs import fit_rules
from stages.train.kinds import encode_for, encode_rules, new_reward
from stages.train.stats import ratio_ci
from stages.train.synthetic import synthetic_demos

GRID = Grid((10.0, 10.0), 0.5)
H = 40


@pytest.fixture(scope="module", params=["circle", "sightings"])
def scored(request: pytest.FixtureRequest) -> tuple:
    spec = FeatureSpec(kind=request.param, seconds_per_step=0.4)
    demos = synthetic_demos(np.random.default_rng(4), 10, GRID)
    data = encode_for(demos, GRID, spec, H)
    model = new_reward(spec, (16, 16), seed=2)
    if spec.kind == "sightings":  # a fresh one is flat (r = e = 0): ties everywhere; give it a shape
        gen = torch.Generator().manual_seed(2)
        with torch.no_grad():
            for name in ("rho", "wall"):
                last = model.mlps()[name].linears[-1]
                last.weight.copy_(torch.randn(last.weight.shape, generator=gen))
    bc, _ = train_bc(demos, data, hidden=(16, 16), epochs=2, lr=1e-3, seed=0, progress=False)
    sight = encode_rules(demos, GRID, spec, H)
    fit = FitSettings(epochs=1, lr=0.1, cost_lr=0.1, batch_size=5, horizon=H, seed=0)
    rules, _ = fit_rules(sight, None, fit)
    settings = EvalSettings(horizon=H, success_radius_m=0.5, seed=0, samples=2)
    results = evaluate(model, demos, data, settings, bc, rules={k: (m, sight) for k, m in rules.items()})
    return spec, demos, data, model, results


def test_one_success_function_and_the_same_decisions_for_every_model(scored: tuple) -> None:
    _, demos, _, _, results = scored
    for d, r in zip(demos, results, strict=True):
        assert set(r.models) == set(MODELS)
        for name in ("irl", "bc", *RULE_MODELS, "humans"):
            m = r.models[name]
            assert m["success"] == float(m["final_distance_m"] <= 0.5), name
        end = d.track_xy[-1]
        assert r.models["humans"]["final_distance_m"] == pytest.approx(np.linalg.norm(end - d.goal_xy))
        likely = ("irl", "bc", "uniform", *RULE_MODELS)
        with_nll = {n for n in likely if r.models[n]["nll"] is not None}
        assert with_nll == (set(likely) if r.scored_nll else set())
        assert r.scored_nll == (d.n_moves < H) and r.n_actions == d.n_moves + 1


def test_evaluation_replays_what_the_numpy_planner_does(scored: tuple) -> None:
    spec, demos, data, model, results = scored
    policy = as_policy(model, GRID, H, spec)
    plans = causal_plans(model, data)
    for i, d in enumerate(demos):
        seen = d.sightings if spec.kind == "sightings" else d.stimulus
        # the log ends with the episode: no plan after the human's last step
        robot = policy.causal_rollout(GRID, int(d.states[0]), seen, d.t0, replan_until=min(d.n_moves, H - 1))
        assert np.array_equal(robot, plans.rollout(i, int(d.states[0])))
        assert np.array_equal(robot, results[i].paths["irl"])


def test_folds_are_disjoint_and_hold_everyone_out_once() -> None:
    people = [f"p-{i:02d}" for i in range(13)]
    folds = plan_folds(people, 5)
    assert sorted(p for f in folds for p in f.test) == people
    for f in folds:
        parts = [set(f.test), set(f.validation), set(f.train)]
        assert set().union(*parts) == set(people) and sum(map(len, parts)) == len(people)
        assert f.validation and f.train


def test_bootstrap_interval_resamples_participants() -> None:
    rng = np.random.default_rng(0)
    same = ratio_ci({"a": 2.0, "b": 4.0}, {"a": 4.0, "b": 8.0}, rng)
    assert same["mean"] == 0.5 and same["ci95"] == [0.5, 0.5]  # every person at 0.5: no spread
    mixed = ratio_ci({"a": 0.0, "b": 10.0, "c": 5.0}, {"a": 10.0, "b": 10.0, "c": 10.0}, rng)
    assert mixed["mean"] == 0.5 and mixed["ci95"][0] < 0.5 < mixed["ci95"][1]
    assert ratio_ci({}, {}, rng) == {"mean": None, "ci95": None}


def test_the_training_loss_is_the_scored_causal_likelihood(scored: tuple) -> None:

    from stages.train.causal import causal_nll  # noqa: PLC0415

    _, demos, data, model, results = scored
    loss = causal_nll(model, data, torch.arange(len(demos))).detach().numpy()
    for i, r in enumerate(results):
        if r.scored_nll:
            assert loss[i] == pytest.approx(r.models["irl"]["nll"], rel=1e-5)
