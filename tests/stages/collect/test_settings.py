"""DeFINE's own StreamingAssets files are read as DeFINE reads them; a lab's folder works the same way."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from stages.collect import DEFAULT_SETTINGS, StudySettings, load_settings
from stages.collect.errors import CollectConfigError, SettingsFileError
from stages.collect.plan import draw_plan


def _load(
    folder: Path = DEFAULT_SETTINGS,
    *,
    scenario: str = "scenario1",
    scoring: str = "Method 1",
    locomotion: str = "keyboard",
    trials_per_block: int | None = None,
) -> StudySettings:
    return load_settings(
        folder,
        scenario=scenario,
        environment="default",
        locomotion=locomotion,
        scoring=scoring,
        trials_per_block=trials_per_block,
    )


def test_every_shipped_scenario_and_scoring_method_loads() -> None:
    for scenario in ("scenario1", "scenario2", "scenario3"):
        for scoring in ("Method 1", "Method 2", "Method 3"):
            st = _load(scenario=scenario, scoring=scoring)
            assert st.n_training == 15 and st.n_testing == 15 and st.trial_time == 120
    s2 = _load(scenario="scenario2")
    assert s2.starts == ((4.5, 4.5, -135.0), (-4.5, -4.5, 45.0)) and s2.goals == ((2.0, 1.0),)
    assert "n_practice_trials" in s2.scenario  # DeFINE's older key names are kept


def test_method_3_deadzone_typo_reads_as_zero_like_minijson() -> None:
    assert _load(scoring="Method 3").score["distance_deadzone"] == 0


def test_trials_per_block_overrides_the_counts_in_the_copy() -> None:
    st = _load(trials_per_block=3)
    assert (st.n_training, st.n_testing) == (3, 3)
    assert st.scenario["n_training_trials"] == 3 and st.scenario["n_testing_trials"] == 3


def test_plan_follows_define_blocks() -> None:
    st = _load(trials_per_block=4)
    plan = draw_plan(st, np.random.default_rng(0))
    assert [p.block_num for p in plan] == [1] * 4 + [2] * 4
    assert all(p.active_goal is None and p.walls and p.fly_radius == 0.75 for p in plan[:4])
    assert all(p.active_goal in (0, 1) and not p.walls and p.fly_radius == 1.5 for p in plan[4:])
    draws = {p.active_goal for seed in range(20) for p in draw_plan(st, np.random.default_rng(seed))[4:]}
    assert draws == {0, 1}  # both goals get picked


def test_a_lab_folder_is_read_and_its_mistakes_named(tmp_path: Path) -> None:
    lab = tmp_path / "StreamingAssets"
    for sub in ("Scenario", "Environment", "Locomotion", "Scoring"):
        (lab / sub).mkdir(parents=True)
        for f in (DEFAULT_SETTINGS / sub).iterdir():
            (lab / sub / f.name).write_bytes(f.read_bytes())
    custom = {
        "n_training_trials": 2,
        "n_testing_trials": 1,
        "trial_time": 60,
        "start_1": [0, -4, 0],
        "end_1": [1, 2],
    }
    (lab / "Scenario" / "mine.json").write_text(json.dumps(custom))
    st = _load(lab, scenario="mine")
    assert st.experiment == "mine_keyboard" and st.goals == ((1.0, 2.0),)
    (lab / "Scenario" / "broken.json").write_text('{"n_training_trials": 2, "end_1": [1, ]')
    with pytest.raises(SettingsFileError, match=r"broken\.json: not a DeFINE settings file"):
        _load(lab, scenario="broken")
    (lab / "Scenario" / "nogoal.json").write_text(
        '{"n_training_trials": 1, "n_testing_trials": 1, "trial_time": 9}'
    )
    with pytest.raises(SettingsFileError, match="needs at least start_1 and end_1"):
        _load(lab, scenario="nogoal")
    with pytest.raises(CollectConfigError, match="keyboard"):
        _load(lab, locomotion="teleport")
