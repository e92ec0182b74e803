"""Small DeFINE sessions for tests: the real layout and formats, with knobs for every bad-input class."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

HEADER4 = "time,pos_x,pos_z,rot_y"
HEADER6 = "time,pos_x,pos_z,rot_y,Sound On,Lights On"
GOALS = ((3.0, -4.0), (-4.0, 3.0))
START = (-4.5, -4.5, 45.0)
LOG = "timestamp,log_type,message\n0,Log,Loaded: C:\\Users\\Onur\\Desktop\\list.csv\n1.5,Warning,x\n"
TR_HEADER = (
    "directory,experiment,ppid,session_num,trial_num,block_num,trial_num_in_block,start_time,end_time,time,"
    "distance,score,{scoring}path_length,player_movement_filename"
)


def movement_rows(t0: float, goal: tuple[float, float], n: int = 40, six: bool = False) -> list[str]:
    """A straight walk from the start to near ``goal`` in ``n`` frames (DeFINE number formatting)."""
    rows = []
    for i in range(n):
        f = i / (n - 1)
        x = START[0] + f * (goal[0] - START[0]) * 0.95
        z = START[1] + f * (goal[1] - START[1]) * 0.95
        heading = math.degrees(math.atan2(goal[0] - START[0], goal[1] - START[1])) % 360
        row = f"{t0 + 0.02 * i:.3f},{round(x, 4):g},{round(z, 4):g},{round(heading, 4):g}"
        rows.append(row + (",True,False" if six else ""))
    return rows


@dataclass
class SessionSpec:
    """What to write. ``trials`` is (block, goal index) per trial; ``movement`` overrides file texts."""

    root: Path
    experiment: str = "scenario1_keyboard"
    ppid: str = "P_190607133219"
    session: int = 1
    trials: tuple[tuple[int, int], ...] = ((1, 0), (1, 1), (2, 1), (2, 0))
    six_columns: bool = False
    scoring_method: str | None = None
    new_keys: bool = False
    with_results: bool = True
    marked_bad: bool = False
    details: dict[str, Any] | None = field(
        default_factory=lambda: {
            "ppid": "P_190607133219",
            "age": 32,
            "gender": "Female",
            "degree": "Bachelor's",
            "background": "Onur's lab, onur@example.org",
        }
    )
    skip_files: tuple[str, ...] = ()
    movement: dict[int, bytes] = field(default_factory=dict)

    @property
    def folder(self) -> Path:
        return self.root / self.experiment / self.ppid / f"S{self.session:03d}"


def _json(value: Any) -> str:
    return json.dumps(value, indent=8)


def write_session(spec: SessionSpec) -> Path:
    """Write the session; return its folder."""
    folder = spec.folder
    folder.mkdir(parents=True, exist_ok=True)
    n_train = sum(1 for b, _ in spec.trials if b == 1)
    counts = (
        {"n_training_trials": n_train, "n_testing_trials": len(spec.trials) - n_train}
        if spec.new_keys
        else {"n_practice_trials": n_train, "n_main_trials": len(spec.trials) - n_train}
    )
    scenario = {
        **counts,
        "trial_time": 120,
        "start_1": list(START),
        "end_1": list(GOALS[0]),
        "end_2": list(GOALS[1]),
    }
    environment = {
        "remove_walls_for_test": True,
        "one_active_goal_in_test": True,
        "fly_test_radius": 1.5,
        "fly_training_radius": 0.75,
        "fly_speed": 1,
        "fly_min_height": 0.75,
        "fly_max_height": 1.25,
        "room_size": [10, 4, 10],
    }
    files: dict[str, str] = {
        "scenarioSettings.json": _json(scenario),
        "environmentSettings.json": _json(environment),
        "locomotionSettings.json": _json({"locomotion": "keyboard", "speed": 3, "rotation_speed": 85}),
        "notes.json": _json(
            {"session_marked_as_bad": spec.marked_bad, "notes": ["Onur says hi on 07/06/2019"]}
        ),
        "log.csv": LOG,
    }
    if spec.details is not None:
        files["participant_details.json"] = _json(spec.details)
    scoring = "scoring_method," if spec.scoring_method else ""
    results = [TR_HEADER.format(scoring=scoring)]
    t0, in_block = 100.0, {1: 0, 2: 0}
    for trial, (block, goal_index) in enumerate(spec.trials, 1):
        goal = GOALS[goal_index]
        rows = movement_rows(t0, goal, six=spec.six_columns)
        name = f"player_movement_T{trial:03d}.csv"
        body = spec.movement.get(trial)
        text = (HEADER6 if spec.six_columns else HEADER4) + "\n" + "\n".join(rows) + "\n"
        (folder / name).write_bytes(body if body is not None else text.encode())
        last = rows[-1].split(",")
        distance = math.hypot(float(last[1]) - goal[0], float(last[2]) - goal[1])
        in_block[block] += 1
        method = f"{spec.scoring_method}," if spec.scoring_method else ""
        results.append(
            f"{spec.experiment}/{spec.ppid}/S{spec.session:03d},{spec.experiment},{spec.ppid},{spec.session},"
            f"{trial},{block},{in_block[block]},{t0},{t0 + 0.8},0.8,{distance},500.5,{method}7.5,{name}"
        )
        t0 += 1.0
    if spec.with_results:
        files["trial_results.csv"] = "\n".join(results) + "\n"
    for name, text in files.items():
        if name not in spec.skip_files:
            (folder / name).write_text(text)
    return folder
