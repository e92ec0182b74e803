"""The flies a trial shows, moved as DeFINE moves them and seeded as ingest reconstructs them.

DeFINE's fly is a random radial and height walk that it never logs (:mod:`stages.common.nav.stimulus`). Ingest
rebuilds a plausible one from a seed made of the scenario, session, trial, goal and the trial's first logged
time. The page asks for its trial's walks once row 0's time is known, and the server draws them from that
same seed: the fly a participant watched in the browser is exactly the stimulus track ingest writes for the
episode (on DeFINE's own data it can only be a plausible one). Nothing of it is logged.
"""

from __future__ import annotations

from typing import Any

from stages.collect.plan import TrialSpec
from stages.collect.settings import StudySettings
from stages.common.define.format import format_single
from stages.common.define.names import scenario_label
from stages.common.nav.stimulus import FIXED_DT, FlySpec, fly_path, fly_seed

__all__ = ["fly_walks", "logged_time"]


def logged_time(t: float) -> float:
    """``t`` as the movement file logs it and ingest reads it back."""
    return float(format_single(round(t, 4)))


def fly_walks(st: StudySettings, session_num: int, spec: TrialSpec, t0: float) -> dict[str, Any]:
    """The walks of the trial's flies (every goal in training, the active goal in the test block)."""
    fly = FlySpec.from_environment(st.environment, spec.fly_radius)  # settings.py requires every fly key
    start = logged_time(t0)
    label = scenario_label(st.experiment)
    goals = range(len(st.goals)) if spec.active_goal is None else (spec.active_goal,)
    walks = []
    for g in goals:
        seed = fly_seed(label, session_num, spec.trial_num, g, start)
        path = fly_path(start, st.trial_time + 1.0, st.goals[g], fly, seed)
        walks.append(
            {
                "offset": [round(float(v), 6) for v in path.offset],
                "height": [round(float(v), 6) for v in path.height],
            }
        )
    return {"t0": start, "dt": FIXED_DT, "flies": walks}
