"""Repeated cross-validation: folds hold layouts out, do not depend on the pseudonym key, and repeat."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from schemas import validate
from stages.train.cv import (
    Figures,
    layout_of,
    layouts_held_out,
    plan_folds,
    repeated_ratio_ci,
    repeats_from_record,
)
from stages.train.errors import TrainConfigError
from stages.train.stats import ratio_ci

# 12 people: 4 share one layout (DeFINE's scenario1), 8 have their own.
LAYOUTS = {f"p-{i:02d}": {"shared" if i < 4 else f"own-{i}"} for i in range(12)}


def _test_sets(folds: list) -> list[set[str]]:
    return [set(f.test) for f in folds]


def test_no_test_persons_layout_is_in_training_or_validation() -> None:
    for repeat in range(3):
        folds = plan_folds(LAYOUTS, 5, layouts=LAYOUTS, repeat=repeat, seed=7)
        assert sorted(p for f in folds for p in f.test) == sorted(LAYOUTS)
        for f in folds:
            test_layouts = {x for p in f.test for x in LAYOUTS[p]}
            seen = {x for p in f.train + f.validation for x in LAYOUTS[p]}
            assert not test_layouts & seen
            assert f.validation and f.train
        sharing = [f for f in folds if "p-00" in f.test]
        assert {"p-00", "p-01", "p-02", "p-03"} <= set(sharing[0].test)


def test_a_new_key_gives_the_same_folds() -> None:
    """Pseudonyms under another key are other names in another sorted order; the folds are the same people."""
    rename = {
        p: f"q-{h}" for p, h in zip(LAYOUTS, np.random.default_rng(3).permutation(100)[:12], strict=True)
    }
    other = {rename[p]: v for p, v in LAYOUTS.items()}
    assert sorted(other) != [rename[p] for p in sorted(LAYOUTS)]  # the key changed the order
    for repeat in range(3):
        mine = plan_folds(LAYOUTS, 5, layouts=LAYOUTS, repeat=repeat, seed=1)
        theirs = plan_folds(other, 5, layouts=other, repeat=repeat, seed=1)
        assert [{rename[p] for p in s} for s in _test_sets(mine)] == _test_sets(theirs)


def test_repeats_draw_other_folds_and_a_seed_repeats_itself() -> None:
    draws = [_test_sets(plan_folds(LAYOUTS, 5, layouts=LAYOUTS, repeat=r, seed=0)) for r in range(3)]
    assert draws[0] != draws[1] and draws[1] != draws[2]
    assert draws[1] == _test_sets(plan_folds(LAYOUTS, 5, layouts=LAYOUTS, repeat=1, seed=0))


def test_too_few_layout_groups_fall_back_to_participants_and_say_so() -> None:
    layouts = {f"p-{i}": {"one" if i < 5 else "two"} for i in range(9)}
    assert not layouts_held_out(layouts, layouts, 5) and layouts_held_out(layouts, layouts, 2)
    folds = plan_folds(layouts, 5, layouts=layouts)
    assert sorted(p for f in folds for p in f.test) == sorted(layouts) and all(f.test for f in folds)
    with pytest.raises(TrainConfigError, match="3 participants cannot fill 5 folds"):
        plan_folds(["a", "b", "c"], 5)


def test_layout_from_meta_else_from_room_and_goals() -> None:
    assert layout_of({"layout": "L-7", "goals": [[1.0, 2.0]]}) == "L-7"
    a = layout_of({"room_size": [10, 4, 10], "goals": [[3.0, -4.0], [-4.0, 3.0]]})
    b = layout_of({"room_size": [10, 4, 10], "goals": [[3.001, -4.0], [-4.0, 3.0]]})
    c = layout_of({"room_size": [8, 4, 8], "goals": [[3.0, -4.0], [-4.0, 3.0]]})
    assert a == b and a != c and a is not None
    assert layout_of({"goals": None}) is None


def test_one_repeat_is_the_pooled_figure() -> None:
    num, den = {"a": 1.0, "b": 6.0, "c": 2.0}, {"a": 4.0, "b": 8.0, "c": 5.0}
    one, each = repeated_ratio_ci([(num, den)], np.random.default_rng(5))
    assert one == ratio_ci(num, den, np.random.default_rng(5)) and each == [one["mean"]]


def test_repeats_average_and_their_spread_is_kept() -> None:
    first = ({"a": 1.0, "b": 1.0}, {"a": 2.0, "b": 2.0})  # 0.5
    second = ({"a": 3.0, "b": 3.0}, {"a": 4.0, "b": 4.0})  # 0.75
    fig, each = repeated_ratio_ci([first, second], np.random.default_rng(0))
    assert each == [0.5, 0.75] and fig["mean"] == 0.625 and fig["ci95"] == [0.625, 0.625]


def test_a_repeated_run_reports_the_mean_over_repeats_and_their_spread(tmp_path: Path) -> None:
    from stages.common.nav.mdp import Grid  # noqa: PLC0415
    from stages.train import TrainConfig, train_on_demos  # noqa: PLC0415
    from stages.train.synthetic import synthetic_demos  # noqa: PLC0415

    grid = Grid((10.0, 10.0), 0.5)
    demos = synthetic_demos(np.random.default_rng(2), 24, grid, n_participants=6)
    config = TrainConfig(
        tmp_path / "ds", tmp_path / "run", curriculum="none", epochs=2, folds=3, repeats=2, horizon=40,
        batch_size=8, hidden=(16, 16), bc_epochs=2, progress=False, workers=1, samples_per_episode=1,
    )  # fmt: skip
    cv = train_on_demos(config, demos, grid, None).metrics["cv"]
    record = json.loads((tmp_path / "run" / "scores.json").read_text())
    validate("miracle.scores", record, "scores.json")
    assert record["repeats"] == 2 and len(record["episodes"]) == 2 * len(demos)
    again = Figures(np.random.default_rng([config.seed, 2024])).model(repeats_from_record(record), "irl")
    for metric in ("success", "nll_per_move", "dtw_to_human_m"):  # the figures come from these rows
        assert again[metric]["mean"] == pytest.approx(cv["models"]["irl"][metric]["mean"], abs=1e-5)
    rep = cv["repeats"]
    assert rep["count"] == 2 and rep["participants_without_layout"] == 6  # synthetic demos carry no goals
    assert [sorted(p for f in r for p in f) for r in rep["test_participants"]] == [
        sorted(cv_people(demos))
    ] * 2
    assert rep["test_participants"][0] != rep["test_participants"][1]
    success = rep["spread"]["irl"]["success"]
    assert len(success["per_repeat"]) == 2
    assert cv["models"]["irl"]["success"]["mean"] == pytest.approx(np.mean(success["per_repeat"]), abs=1e-6)
    assert cv["episodes"] == len(demos)


def cv_people(demos: list) -> set[str]:
    return {d.participant for d in demos}
