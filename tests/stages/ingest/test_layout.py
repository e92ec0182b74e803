"""The layout id: the same for every session run in one layout, different for another layout or room,
made of the settings only, and never mistaken for a date or an id by the personal-data scan."""

from __future__ import annotations

import re

import numpy as np

from stages.ingest.layout import layout_id
from stages.ingest.settings import normalise_settings
from stages.verify.scan import scan_text_for_personal_data

SCENARIO = {"n_training_trials": 1, "start_1": [-4.5, -4.5, 45], "end_1": [3, -4], "end_2": [-4, 3]}
ENVIRONMENT = {"room_size": [10, 4, 10], "fly_speed": 1, "one_active_goal_in_test": True}


def _id(scenario: dict[str, object], environment: dict[str, object]) -> str:
    return layout_id(normalise_settings(scenario, environment))


def test_same_layout_same_id_and_any_change_another() -> None:
    base = _id(SCENARIO, ENVIRONMENT)
    assert re.fullmatch(r"L[0-9a-f]{12}", base)
    # what is not layout (trial counts, fly settings, the build's key names) does not change it
    legacy = {"n_practice_trials": 5, **{k: v for k, v in SCENARIO.items() if k != "n_training_trials"}}
    assert _id(legacy, {**ENVIRONMENT, "fly_speed": 2, "fly_offset": 0.5}) == base
    others = {
        _id({**SCENARIO, "end_2": [-4, 3.1]}, ENVIRONMENT),
        _id({**SCENARIO, "start_1": [-4.5, -4.5, 50]}, ENVIRONMENT),
        _id({**SCENARIO, "start_2": [4.5, 4.5, -135]}, ENVIRONMENT),
        _id(SCENARIO, {**ENVIRONMENT, "room_size": [8, 4, 8]}),
        _id({k: v for k, v in SCENARIO.items() if k != "end_2"}, ENVIRONMENT),
    }
    assert base not in others and len(others) == 5


def test_ids_do_not_read_as_personal_data() -> None:
    rng = np.random.default_rng(0)
    goals = {tuple(round(float(v), 2) for v in rng.uniform(-4, 4, 2)) for _ in range(3000)}
    ids = [_id({**SCENARIO, "end_1": list(goal)}, ENVIRONMENT) for goal in goals]
    assert len(set(ids)) == len(ids) == len(goals)  # digit-only hashes among them: about 1 in 280
    assert scan_text_for_personal_data("\n".join(ids)) == []
    assert scan_text_for_personal_data("L190607133219 L20180607") == []  # a date right after the L
    assert scan_text_for_personal_data("-190607133219")  # the same digits without it would be flagged
