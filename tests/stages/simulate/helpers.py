"""Reading simulated sessions back the plain way (csv, json), as any DeFINE user would."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

SAMPLE_SESSION = Path("scenario1_keyboard/P_190607133219/S001")


def sessions(raw: Path) -> list[Path]:
    return sorted(raw.glob("*_*/P_*/S001"))


def results(session: Path) -> list[dict[str, str]]:
    with (session / "trial_results.csv").open(newline="") as handle:
        return list(csv.DictReader(handle))


def movement(session: Path, trial: int) -> list[dict[str, str]]:
    with (session / f"player_movement_T{trial:03d}.csv").open(newline="") as handle:
        return list(csv.DictReader(handle))


def goals(session: Path) -> list[tuple[float, float]]:
    scenario: dict[str, Any] = json.loads((session / "scenarioSettings.json").read_text())
    return [tuple(v) for k, v in scenario.items() if k.startswith("end_")]


def truth(path: Path) -> dict[tuple[str, str, int, int], tuple[float, float]]:
    doc = json.loads(path.read_text())
    return {(t["experiment"], t["ppid"], t["session"], t["trial"]): tuple(t["goal"]) for t in doc["trials"]}
