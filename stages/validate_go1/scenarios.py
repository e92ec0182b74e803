"""Validation scenarios: the default suite, and a lab's own from JSON (schema ``miracle.scenarios``).

Default suite (``default_suite``): ``n`` scenarios in DeFINE's 10 x 10 m room. Goals cycle through
DeFINE's own goal positions (``end_N`` of its shipped scenarios: (3, -4), (-4, 3), (2, 1), (-3, -1)) and
positions absent from the training data (``novel``); starts cycle through DeFINE's start corners and
novel ones, with headings drawn uniformly. The light hangs ``LIGHT_HEIGHT`` m up, ``LIGHT_OFFSET`` m from
the goal centre in a random direction: the goal circle contains the light's foot, as the fly's mean
position lay on the goal in training. Each scenario draws its foot/floor friction scale from
``U(0.7, 1.3)``, a trunk payload from ``U(-0.5, 2.0)`` kg, and every second one a push of 30-60 N for
0.1 s at 3-8 s. Everything comes from ``np.random.default_rng(seed)``: same seed, same suite.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import schemas
from schemas.errors import SchemaError
from stages.validate_go1.errors import ScenarioError

__all__ = ["LIGHT_HEIGHT", "LIGHT_OFFSET", "Push", "Scenario", "default_suite", "load_scenarios"]

LIGHT_HEIGHT = 0.6  # m
LIGHT_OFFSET = 0.15  # m from the goal centre
ROOM = (10.0, 10.0)
DEFINE_GOALS = ((3.0, -4.0), (-4.0, 3.0), (2.0, 1.0), (-3.0, -1.0))
NOVEL_GOALS = ((0.0, 0.0), (3.5, 3.0), (-1.5, -3.5), (4.0, 0.5), (-2.0, 2.0), (1.0, 3.8))
DEFINE_STARTS = ((-4.5, -4.5), (4.5, 4.5))
NOVEL_STARTS = ((-4.0, 0.0), (0.0, -4.2), (4.2, -3.5), (-3.5, 4.2))
MIN_START_GOAL = 2.0  # m: closer start/goal pairs are skipped in the default suite


@dataclass(frozen=True)
class Push:
    """A horizontal force on the trunk (room frame, N) from ``time_s`` for ``duration_s``."""

    time_s: float
    force: tuple[float, float]
    duration_s: float


@dataclass(frozen=True)
class Scenario:
    """One validation scenario (metres, radians, room frame)."""

    name: str
    room_size: tuple[float, float]
    start: tuple[float, float, float]
    light: tuple[float, float, float]
    goal: tuple[float, float]
    goal_radius: float = 0.3
    timeout_s: float | None = None
    friction_scale: float = 1.0
    trunk_mass_delta: float = 0.0
    push: Push | None = None
    obstacles: tuple[tuple[float, float, float, float], ...] = field(default=())  # (cx, cy, hx, hy)
    novel: bool = False

    def __post_init__(self) -> None:
        hx, hy = self.room_size[0] / 2, self.room_size[1] / 2
        for what, (x, y), margin in (("start", self.start[:2], 0.35), ("goal", self.goal, 0.0)):
            if abs(x) > hx - margin or abs(y) > hy - margin:
                size = f"{self.room_size[0]:g} x {self.room_size[1]:g} m"
                msg = (
                    f"scenario {self.name!r}: {what} ({x:g}, {y:g}) is not inside the {size} room "
                    f"(at least {margin:g} m from the walls); move it"
                )
                raise ScenarioError(msg)
        lx, ly, lz = self.light
        if abs(lx) > hx or abs(ly) > hy or not 0.0 < lz < 5.0:
            msg = (
                f"scenario {self.name!r}: light ({lx:g}, {ly:g}, {lz:g}) must be inside the room, 0 < z < 5 m"
            )
            raise ScenarioError(msg)

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (schema ``miracle.scenarios``, one item)."""
        out = asdict(self)
        out["obstacles"] = [{"center": [cx, cy], "half_size": [sx, sy]} for cx, cy, sx, sy in self.obstacles]
        for key in ("room_size", "start", "light", "goal"):
            out[key] = list(out[key])
        if self.push is not None:
            out["push"] = {**asdict(self.push), "force": list(self.push.force)}
        if self.timeout_s is None:
            del out["timeout_s"]
        return out

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Scenario:
        light = list(d["light"]) + ([LIGHT_HEIGHT] if len(d["light"]) == 2 else [])
        push = d.get("push")
        return cls(
            name=d["name"],
            room_size=(float(d["room_size"][0]), float(d["room_size"][1])),
            start=tuple(float(v) for v in d["start"]),  # type: ignore[arg-type]
            light=tuple(float(v) for v in light),  # type: ignore[arg-type]
            goal=(float(d["goal"][0]), float(d["goal"][1])),
            goal_radius=float(d.get("goal_radius", 0.3)),
            timeout_s=d.get("timeout_s"),
            friction_scale=float(d.get("friction_scale", 1.0)),
            trunk_mass_delta=float(d.get("trunk_mass_delta", 0.0)),
            push=None
            if push is None
            else Push(push["time_s"], (push["force"][0], push["force"][1]), push["duration_s"]),
            obstacles=tuple((*o["center"], *o["half_size"]) for o in d.get("obstacles", [])),
            novel=bool(d.get("novel", False)),
        )


def default_suite(seed: int = 0, n: int = 24) -> list[Scenario]:
    """The default suite (see module doc)."""
    rng = np.random.default_rng(seed)
    goals = [(g, False) for g in DEFINE_GOALS] + [(g, True) for g in NOVEL_GOALS]
    starts = [(s, False) for s in DEFINE_STARTS] + [(s, True) for s in NOVEL_STARTS]
    out: list[Scenario] = []
    k = 0
    while len(out) < n:
        (goal, goal_novel), (start, start_novel) = (
            goals[k % len(goals)],
            starts[(k * 7 + k // 10) % len(starts)],
        )
        k += 1
        if math.dist(goal, start) < MIN_START_GOAL:
            continue
        i = len(out)
        angle = rng.uniform(-math.pi, math.pi)
        light = (
            goal[0] + LIGHT_OFFSET * math.cos(angle),
            goal[1] + LIGHT_OFFSET * math.sin(angle),
            LIGHT_HEIGHT,
        )
        push = None
        if i % 2 == 1:
            direction = rng.uniform(-math.pi, math.pi)
            strength = rng.uniform(30.0, 60.0)
            push = Push(
                round(float(rng.uniform(3.0, 8.0)), 3),
                (round(strength * math.cos(direction), 3), round(strength * math.sin(direction), 3)),
                0.1,
            )
        out.append(
            Scenario(
                name=f"s{i:02d}",
                room_size=ROOM,
                start=(start[0], start[1], round(float(rng.uniform(-math.pi, math.pi)), 4)),
                light=tuple(round(v, 4) for v in light),  # type: ignore[arg-type]
                goal=goal,
                friction_scale=round(float(rng.uniform(0.7, 1.3)), 3),
                trunk_mass_delta=round(float(rng.uniform(-0.5, 2.0)), 3),
                push=push,
                novel=goal_novel or start_novel,
            )
        )
    return out


def load_scenarios(path: Path) -> list[Scenario]:
    """Scenarios from a JSON file, schema-checked; names must be unique."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as err:
        msg = f"{path}: no such scenarios file; pass a JSON file per schemas/json/miracle.scenarios.json"
        raise ScenarioError(msg) from err
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as err:
        msg = f"{path}: not readable JSON ({err}); fix the file (schema miracle.scenarios)"
        raise ScenarioError(msg) from err
    try:
        schemas.validate("miracle.scenarios", doc, str(path))
    except SchemaError as err:
        raise ScenarioError(str(err)) from err
    scenarios = [Scenario.from_dict(d) for d in doc["scenarios"]]
    names = [s.name for s in scenarios]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        msg = f"{path}: scenario names {dupes} appear more than once; names must be unique"
        raise ScenarioError(msg)
    return scenarios
