"""Validation scenarios: their types, the light's motion, and a lab's own file (schema ``miracle.scenarios``).

A scenario's light either hangs still (``light``) or circles the goal like DeFINE's fly (``light_orbit``):

    angle(t) = phase + speed * t
    r(t)     = radius + jitter * (0.6 sin(2.7 speed t + 1.3) + 0.4 sin(5.3 speed t + 0.4))
    light(t) = goal + r(t) (cos angle(t), sin angle(t)),   at ``height_m``

so the goal, which nothing marks, is the centre of the light's circle. With ``visible_fraction`` < 1 the
light blinks: it is lit during 1 s slot ``k`` (``t`` in ``[k, k + 1)``) iff
``frac(0.618034 k + phase / 2 pi) < visible_fraction`` (a fixed, evenly spread on/off pattern). Both are
pure functions of the scenario and time: same scenario, same light.

Every scenario belongs to a ``group`` (a free label; a lab's own scenarios default to ``novel``); the
default suite (:mod:`stages.validate_go1.suite`) uses ``static_light`` and ``hidden_goal``, and the
scenarios built from held-out human trials ``human``.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import schemas
from schemas.errors import SchemaError
from stages.validate_go1.errors import ScenarioError

__all__ = ["LIGHT_HEIGHT", "LightOrbit", "Push", "Scenario", "load_scenarios"]

LIGHT_HEIGHT = 0.6  # m
BLINK_SLOT_S = 1.0
_GOLDEN = 0.618034


@dataclass(frozen=True)
class Push:
    """A horizontal force on the trunk (room frame, N) from ``time_s`` for ``duration_s``."""

    time_s: float
    force: tuple[float, float]
    duration_s: float

    def active(self, t: float) -> bool:
        return self.time_s <= t < self.time_s + self.duration_s

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Push:
        return cls(float(d["time_s"]), (float(d["force"][0]), float(d["force"][1])), float(d["duration_s"]))


@dataclass(frozen=True)
class LightOrbit:
    """The light circling the goal (see module doc); metres, radians, seconds."""

    radius_m: float
    speed_rad_s: float = 1.0
    phase_rad: float = 0.0
    height_m: float = LIGHT_HEIGHT
    jitter_m: float = 0.0
    visible_fraction: float = 1.0

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> LightOrbit:
        return cls(
            radius_m=float(d["radius_m"]),
            speed_rad_s=float(d.get("speed_rad_s", 1.0)),
            phase_rad=float(d.get("phase_rad", 0.0)),
            height_m=float(d.get("height_m", LIGHT_HEIGHT)),
            jitter_m=float(d.get("jitter_m", 0.0)),
            visible_fraction=float(d.get("visible_fraction", 1.0)),
        )


@dataclass(frozen=True)
class Scenario:
    """One validation scenario (metres, radians, room frame).

    Exactly one of ``light`` (a still light, ``(x, y, z)``) and ``orbit`` (a light circling the goal) is
    set. ``novel`` says the layout (room, start or goal) is absent from DeFINE's (the training data's).
    """

    name: str
    room_size: tuple[float, float]
    start: tuple[float, float, float]
    goal: tuple[float, float]
    light: tuple[float, float, float] | None = None
    orbit: LightOrbit | None = None
    goal_radius: float = 0.3
    timeout_s: float | None = None
    friction_scale: float = 1.0
    trunk_mass_delta: float = 0.0
    pushes: tuple[Push, ...] = ()
    obstacles: tuple[tuple[float, float, float, float], ...] = field(default=())  # (cx, cy, hx, hy)
    group: str = "novel"
    novel: bool = True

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
        if (self.light is None) == (self.orbit is None):
            raise ScenarioError(f"scenario {self.name!r}: give exactly one of light and light_orbit")
        if self.light is not None:
            lx, ly, lz = self.light
            if abs(lx) > hx or abs(ly) > hy or not 0.0 < lz < 5.0:
                msg = (
                    f"scenario {self.name!r}: light ({lx:g}, {ly:g}, {lz:g}) must be in the room, 0 < z < 5 m"
                )
                raise ScenarioError(msg)
        else:
            self._check_orbit(hx, hy)

    def _check_orbit(self, hx: float, hy: float) -> None:
        o = self.orbit
        assert o is not None
        if not (o.radius_m > 0 and 0 < o.visible_fraction <= 1 and 0.0 < o.height_m < 5.0):
            msg = (
                f"scenario {self.name!r}: light_orbit needs radius_m > 0, 0 < visible_fraction <= 1 "
                "and 0 < height_m < 5"
            )
            raise ScenarioError(msg)
        reach = o.radius_m + abs(o.jitter_m)
        gx, gy = self.goal
        if abs(gx) + reach > hx or abs(gy) + reach > hy:
            msg = (
                f"scenario {self.name!r}: the light's circle (radius {o.radius_m:g} m + jitter "
                f"{o.jitter_m:g} m around ({gx:g}, {gy:g})) leaves the room; shrink it or move the goal"
            )
            raise ScenarioError(msg)

    @property
    def hidden_goal(self) -> bool:
        """The light circles the goal: nothing but the light's motion tells where the goal is."""
        return self.orbit is not None

    def light_at(self, t: float) -> tuple[float, float, float]:
        """The light's position at time ``t`` (module doc)."""
        if self.light is not None:
            return self.light
        o = self.orbit
        assert o is not None
        w = o.speed_rad_s
        r = o.radius_m + o.jitter_m * (0.6 * math.sin(2.7 * w * t + 1.3) + 0.4 * math.sin(5.3 * w * t + 0.4))
        a = o.phase_rad + w * t
        return (self.goal[0] + r * math.cos(a), self.goal[1] + r * math.sin(a), o.height_m)

    def light_on(self, t: float) -> bool:
        """Whether the light is lit at time ``t`` (a blinking light is dark in some 1 s slots)."""
        o = self.orbit
        if o is None or o.visible_fraction >= 1.0:
            return True
        k = math.floor(t / BLINK_SLOT_S)
        return (k * _GOLDEN + o.phase_rad / (2 * math.pi)) % 1.0 < o.visible_fraction

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (schema ``miracle.scenarios``, one item)."""
        out: dict[str, Any] = {
            "name": self.name,
            "group": self.group,
            "novel": self.novel,
            "room_size": list(self.room_size),
            "start": list(self.start),
            "goal": list(self.goal),
            "goal_radius": self.goal_radius,
            "friction_scale": self.friction_scale,
            "trunk_mass_delta": self.trunk_mass_delta,
            "pushes": [{**asdict(p), "force": list(p.force)} for p in self.pushes],
            "obstacles": [{"center": [cx, cy], "half_size": [sx, sy]} for cx, cy, sx, sy in self.obstacles],
        }
        if self.light is not None:
            out["light"] = list(self.light)
        if self.orbit is not None:
            out["light_orbit"] = asdict(self.orbit)
        if self.timeout_s is not None:
            out["timeout_s"] = self.timeout_s
        return out

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Scenario:
        raw = d.get("light")
        light = None
        if raw is not None:
            z = float(raw[2]) if len(raw) == 3 else LIGHT_HEIGHT
            light = (float(raw[0]), float(raw[1]), z)
        pushes = [Push.from_dict(p) for p in d.get("pushes", [])]
        if d.get("push") is not None:  # the single push of earlier files
            pushes.append(Push.from_dict(d["push"]))
        return cls(
            name=d["name"],
            room_size=(float(d["room_size"][0]), float(d["room_size"][1])),
            start=(float(d["start"][0]), float(d["start"][1]), float(d["start"][2])),
            goal=(float(d["goal"][0]), float(d["goal"][1])),
            light=light,
            orbit=LightOrbit.from_dict(d["light_orbit"]) if d.get("light_orbit") else None,
            goal_radius=float(d.get("goal_radius", 0.3)),
            timeout_s=d.get("timeout_s"),
            friction_scale=float(d.get("friction_scale", 1.0)),
            trunk_mass_delta=float(d.get("trunk_mass_delta", 0.0)),
            pushes=tuple(sorted(pushes, key=lambda p: p.time_s)),
            obstacles=tuple((*o["center"], *o["half_size"]) for o in d.get("obstacles", [])),
            group=str(d.get("group", "novel")),
            novel=bool(d.get("novel", True)),
        )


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
    try:
        scenarios = [Scenario.from_dict(d) for d in doc["scenarios"]]
    except ScenarioError as err:
        raise ScenarioError(f"{path}: {err}") from err
    names = [s.name for s in scenarios]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        msg = f"{path}: scenario names {dupes} appear more than once; names must be unique"
        raise ScenarioError(msg)
    return scenarios
