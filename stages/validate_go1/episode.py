"""One validation episode: the Go1 walks under a controller until success, a fall or the timeout.

The loop (:func:`run_episode`) runs the physics at the model's step (2 ms), the gait every
``control_dt`` (10 ms, 5 steps per ``mj_step(..., nstep=5)`` call) and the controller with a fresh light
reading every ``decide_dt`` (100 ms). Around it, each with one job:

- the light moves along the scenario's orbit (its mocap body, moved when the light is read: a mocap body
  has no effect on the physics) and the pushes act on the trunk, their sum written when one starts or
  ends (:class:`Disturbances`);
- :class:`Monitor` judges every control tick, falls first: a **fall** is the trunk below ``FALL_HEIGHT``
  or its up axis tilted more than ``FALL_TILT``; **success** is the trunk's planar position inside the
  goal circle while its planar speed stays under ``STOP_SPEED`` and its yaw rate under ``STOP_TURN`` for
  ``HOLD_S`` (the robot stopped there
  and so declared its arrival; passing through does not count); otherwise the episode **times out**. It
  also counts wall contacts: the times a robot geom starts touching a wall or box (looked for while the
  trunk is within ``_REACH`` of one, farther than any part of the robot reaches);
- :class:`Trace` records poses (20 Hz), the body's links, commands, readings and the light;
- :func:`score` turns a trace into the metrics, from the trace alone:
  ``spl = success * l_opt / max(l_opt, l)`` with ``l_opt`` the shortest free path from the start to the
  goal circle (the straight line in an empty room) and ``l`` the trunk's planar path length (from the
  20 Hz poses); ``search_fraction``, ``plan_fraction`` and ``approach_fraction`` the shares of ``l``
  walked searching, along the policy's cells and by a hand-written walk to a cue point; the real-time factor
  is simulated seconds per wall-clock second of the loop.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Protocol

import mujoco
import numpy as np

from stages.validate_go1.gait import GaitController, Measurement, Twist
from stages.validate_go1.go1_constants import FEET, LEGS
from stages.validate_go1.mapping import RangeScan, RangeScanner
from stages.validate_go1.navigator import Mode
from stages.validate_go1.occupancy import Occupancy
from stages.validate_go1.scenarios import Scenario
from stages.validate_go1.scene import Scene
from stages.validate_go1.sensing import LightReading, Sensor

__all__ = [
    "FALL_HEIGHT",
    "FALL_TILT",
    "HOLD_S",
    "STOP_DRIFT",
    "STOP_TURN",
    "Controller",
    "EpisodeResult",
    "Monitor",
    "Outcome",
    "Trace",
    "run_episode",
    "score",
]

FALL_HEIGHT = 0.15  # m
FALL_TILT = 0.8  # rad
STOP_DRIFT = 0.1  # m: the trunk counts as stopped while it stays this close to where it stopped
STOP_TURN = 0.3  # rad: and turns less than this
HOLD_S = 1.0  # s stopped inside the goal circle for a success
_COS_FALL = math.cos(FALL_TILT)
_REACH = 0.7  # m: no part of the robot reaches farther from the trunk's centre (0.61 m, joints at limits)


class Outcome(StrEnum):
    SUCCESS = "success"
    FALL = "fall"
    TIMEOUT = "timeout"


class Controller(Protocol):
    """Turns time, a pose and a light reading into a velocity command (called every ``decide_dt``)."""

    mode: Mode
    plans: list[np.ndarray]

    def see(self, scan: RangeScan) -> None:
        """A range scan (walls and boxes), just before each :meth:`command`."""

    def command(self, t: float, x: float, y: float, yaw: float, reading: LightReading) -> Twist: ...


@dataclass
class Trace:
    """What an episode leaves: the recorder's input and :func:`score`'s."""

    pose: list[tuple[float, float, float, float, float]] = field(default_factory=list)  # t, x, y, z, yaw
    body: list[tuple[float, list[float]]] = field(default_factory=list)  # t, trunk quat + 12 link points
    commands: list[tuple[float, float, float, float, str]] = field(
        default_factory=list
    )  # t, vx, vy, wz, mode
    readings: list[tuple[float, bool, float, float]] = field(
        default_factory=list
    )  # t, visible, bearing, range
    light: list[tuple[float, float, float, float, bool]] = field(default_factory=list)  # t, x, y, z, lit
    plan_times: list[float] = field(default_factory=list)  # when each of the controller's plans was made
    outcome: Outcome = Outcome.TIMEOUT
    end_s: float = 0.0
    goal_s: float | None = None  # when the robot stopped inside the goal circle, for a success
    wall_contacts: int = 0
    wall_s: float = 0.0


@dataclass(frozen=True)
class EpisodeResult:
    """Outcome and metrics of one episode (JSON-ready)."""

    scenario: str
    controller: str
    outcome: str  # success | fall | timeout
    sim_time_s: float
    time_to_goal_s: float | None
    path_length_m: float
    shortest_m: float
    spl: float
    final_distance_m: float
    wall_contacts: int
    approach_fraction: float  # share of the path walked by a hand-written walk to a cue point
    search_fraction: float  # share of the path walked searching (nothing seen yet)
    plan_fraction: float  # share of the path walked along the policy's cells
    plans: int
    wall_time_s: float
    real_time_factor: float

    @property
    def success(self) -> bool:
        return self.outcome == "success"


def measure(data: mujoco.MjData) -> tuple[Measurement, float]:
    """What the gait reads (trunk yaw frame) and the trunk's yaw."""
    meas, yaw, _ = _read(data)
    return meas, yaw


def _read(data: mujoco.MjData) -> tuple[Measurement, float, list[float]]:
    """:func:`measure` and the positions it was read from (``qpos`` as floats, one copy a tick)."""
    q = data.qpos.tolist()
    w, x, y, z = q[3:7]
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    v0, v1, _, _, _, wz = data.qvel[:6].tolist()
    c, s = math.cos(yaw), math.sin(yaw)
    return Measurement(c * v0 + s * v1, -s * v0 + c * v1, wz, roll, pitch, q[2], q[7:19]), yaw, q


@dataclass
class Disturbances:
    """What the scenario does to the world: the light's motion and the pushes."""

    scene: Scene
    scenario: Scenario

    def __post_init__(self) -> None:
        pushes = self.scenario.pushes
        self._changes = sorted({p.time_s for p in pushes} | {p.time_s + p.duration_s for p in pushes})
        self._next = -math.inf  # the time of the next push to start or end: the force is set then

    def apply(self, data: mujoco.MjData, t: float) -> None:
        """The light and the pushes at time ``t``."""
        self.move_light(data, t)
        self.push(data, t)

    def move_light(self, data: mujoco.MjData, t: float) -> tuple[float, float, float]:
        """The light's mocap body to where it is at ``t`` (a mocap body does not touch the physics: the
        loop moves it when the light is read); returns the position."""
        light = self.scenario.light_at(t)
        data.mocap_pos[self.scene.light_mocap] = light
        return light

    def push(self, data: mujoco.MjData, t: float) -> None:
        """The sum of the pushes active at ``t`` on the trunk, written when a push starts or ends."""
        if t < self._next:
            return
        force = [0.0, 0.0]
        for p in self.scenario.pushes:
            if p.active(t):
                force[0] += p.force[0]
                force[1] += p.force[1]
        data.xfrc_applied[self.scene.trunk, :2] = force
        self._next = next((c for c in self._changes if c > t), math.inf)


@dataclass
class Monitor:
    """Judges the episode every tick (module doc): falls first, then success; counts wall contacts."""

    scene: Scene
    scenario: Scenario
    tick_dt: float
    stop: tuple[float, float, float, float] | None = None  # (t, x, y, yaw) where the current stop began
    touching: bool = False
    contacts: int = 0

    def __post_init__(self) -> None:
        s = self.scenario
        self._near = (s.room_size[0] / 2 - _REACH, s.room_size[1] / 2 - _REACH)
        self._boxes = [(cx, cy, hx + _REACH, hy + _REACH) for cx, cy, hx, hy in s.obstacles]
        self._r2 = s.goal_radius**2

    def check(
        self, data: mujoco.MjData, yaw: float, declared: bool, qpos: list[float] | None = None
    ) -> Outcome | None:
        """The outcome if the episode ends now (``yaw``: the trunk's, after the step; ``declared``: the
        controller says it has arrived; ``qpos``: ``data.qpos`` as floats if the caller has them), else
        None. Contacts are looked for only with the trunk within ``_REACH`` of a wall or box."""
        q = data.qpos.tolist() if qpos is None else qpos
        if q[2] < FALL_HEIGHT or 1.0 - 2.0 * (q[4] ** 2 + q[5] ** 2) < _COS_FALL:
            return Outcome.FALL
        x, y = q[0], q[1]
        if (
            abs(x) > self._near[0]
            or abs(y) > self._near[1]
            or any(abs(x - cx) < hx and abs(y - cy) < hy for cx, cy, hx, hy in self._boxes)
        ):
            now = _touching(data, self.scene.walls, self.scene.robot_geoms)
            self.contacts += int(now and not self.touching)
            self.touching = now
        gx, gy = self.scenario.goal
        if not declared or (x - gx) ** 2 + (y - gy) ** 2 >= self._r2:
            self.stop = None
            return None
        t = float(data.time)
        s = self.stop
        if s is None or math.hypot(x - s[1], y - s[2]) > STOP_DRIFT or abs(_wrap(yaw - s[3])) > STOP_TURN:
            self.stop = (t, x, y, yaw)
            return None
        return Outcome.SUCCESS if t - s[0] >= HOLD_S - 1e-9 else None


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


class _BodyRecord:
    """The trunk's quaternion and each leg's hip joint (thigh body), knee (calf body) and foot (geom), legs
    FR, FL, RR, RL: gathered from MuJoCo's arrays at each record, rounded to 0.1 mm at the end."""

    def __init__(self, model: mujoco.MjModel) -> None:
        body = mujoco.mjtObj.mjOBJ_BODY
        parts = ("thigh", "calf")
        self._bodies = np.asarray(
            [mujoco.mj_name2id(model, body, f"{leg}_{part}") for leg in LEGS for part in parts]
        )
        self._feet = np.asarray([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, foot) for foot in FEET])
        # where each recorded number is in [quat (4), thigh and calf points (8 x 3), feet points (4 x 3)]
        order = [0, 1, 2, 3]
        for leg in range(len(LEGS)):
            order += [4 + 6 * leg + k for k in range(6)] + [4 + 24 + 3 * leg + k for k in range(3)]
        self._order = np.asarray(order)
        self._times: list[float] = []
        self._points: list[np.ndarray] = []

    def add(self, t: float, data: mujoco.MjData) -> None:
        self._times.append(t)
        self._points.append(
            np.concatenate(
                (data.qpos[3:7], data.xpos[self._bodies].ravel(), data.geom_xpos[self._feet].ravel())
            )
        )

    def rows(self) -> list[tuple[float, list[float]]]:
        """``Trace.body``: (t, 4 + 12 x 3 numbers) per record."""
        if not self._points:
            return []
        points = np.round(np.stack(self._points)[:, self._order], 4).tolist()
        return list(zip(self._times, points, strict=True))


def run_episode(
    scene: Scene,
    data: mujoco.MjData,
    scenario: Scenario,
    controller: Controller,
    *,
    gait: GaitController,
    sensor: Sensor,
    timeout_s: float,
    scanner: RangeScanner | None = None,
    record_dt: float = 0.05,
    decide_dt: float = 0.1,
    step: Callable[..., None] = mujoco.mj_step,
) -> Trace:
    """Run one episode from the scenario's start (the caller randomised the model). ``step`` advances
    the physics, ``step(model, data, nstep=k)``: the benchmark passes a timed ``mujoco.mj_step``."""
    model = scene.model
    scene.reset(data, scenario.start, gait.params.height)
    gait.reset()
    nstep = max(1, round(gait.params.control_dt / model.opt.timestep))
    tick_dt = nstep * model.opt.timestep
    decide_every = max(1, round(decide_dt / tick_dt))
    record_every = max(1, round(record_dt / tick_dt))
    world = Disturbances(scene, scenario)
    monitor = Monitor(scene, scenario, tick_dt)
    bodies = _BodyRecord(model)
    trace = Trace()
    command: Twist = (0.0, 0.0, 0.0)
    wall0 = time.perf_counter()
    meas, yaw, q = _read(data)  # then once per tick, after the step (the monitor's and the next tick's)
    for tick in range(math.ceil(timeout_s / tick_dt)):
        t = tick * tick_dt
        world.push(data, t)
        x, y = q[0], q[1]
        if tick % decide_every == 0:
            light = world.move_light(data, t)  # the light is read only here
            lit = scenario.light_on(t)
            reading = sensor.read(data, x, y, yaw, lit=lit)
            if scanner is not None:
                controller.see(scanner.scan(data, yaw))
            command = controller.command(t, x, y, yaw, reading)
            if len(controller.plans) > len(trace.plan_times):
                trace.plan_times.append(t)
            trace.commands.append((t, *command, controller.mode.value))
            trace.readings.append((t, reading.visible, reading.bearing, reading.range))
            trace.light.append((t, *light, lit))
        if tick % record_every == 0:
            trace.pose.append((t, x, y, meas.height, yaw))
            bodies.add(t, data)
        data.ctrl[:12] = gait.step(command, meas)
        step(model, data, nstep=nstep)
        meas, yaw, q = _read(data)
        outcome = monitor.check(data, yaw, controller.mode is Mode.ARRIVED, q)
        if outcome is not None:
            trace.outcome = outcome
            break
    trace.wall_s = time.perf_counter() - wall0
    trace.end_s = float(data.time)
    if trace.outcome is Outcome.SUCCESS:
        trace.goal_s = trace.end_s - HOLD_S
    trace.wall_contacts = monitor.contacts
    meas, yaw = measure(data)
    trace.pose.append((trace.end_s, float(data.qpos[0]), float(data.qpos[1]), meas.height, yaw))
    bodies.add(trace.end_s, data)
    trace.body = bodies.rows()
    return trace


def _path_by_mode(trace: Trace) -> dict[str, float]:
    """Path length (m) walked in each command mode (the mode of the command in force)."""
    times = np.asarray([c[0] for c in trace.commands])
    modes = [c[4] for c in trace.commands]
    out: dict[str, float] = {}
    for (t0, x0, y0, _, _), (_, x1, y1, _, _) in zip(trace.pose, trace.pose[1:], strict=False):
        k = int(np.searchsorted(times, t0, side="right")) - 1
        if k >= 0:
            out[modes[k]] = out.get(modes[k], 0.0) + math.hypot(x1 - x0, y1 - y0)
    return out


def shortest_path(scenario: Scenario) -> float:
    """``l_opt``: the shortest free path from the start to the goal circle (module doc)."""
    occ = Occupancy(scenario.room_size, scenario.obstacles)
    start = (scenario.start[0], scenario.start[1])
    length = occ.path_length(start, occ.nearest_free(*scenario.goal))
    if not math.isfinite(length):
        length = math.dist(start, scenario.goal)
    return max(0.0, length - scenario.goal_radius)


def score(trace: Trace, scenario: Scenario, controller: str, plans: int) -> EpisodeResult:
    """The metrics of one episode from its trace (module doc)."""
    xy = np.asarray([(x, y) for _, x, y, _, _ in trace.pose])
    path = float(np.sum(np.hypot(*np.diff(xy, axis=0).T))) if len(xy) > 1 else 0.0
    shortest = shortest_path(scenario)
    success = trace.outcome is Outcome.SUCCESS
    spl = shortest / max(shortest, path, 1e-9) if success else 0.0
    by_mode = _path_by_mode(trace)

    def share(mode: Mode) -> float:
        return round(min(1.0, by_mode.get(mode.value, 0.0) / path), 4) if path > 0 else 0.0

    return EpisodeResult(
        scenario=scenario.name,
        controller=controller,
        outcome=trace.outcome.value,
        sim_time_s=round(trace.end_s, 4),
        time_to_goal_s=None if trace.goal_s is None else round(trace.goal_s, 4),
        path_length_m=round(path, 4),
        shortest_m=round(shortest, 4),
        spl=round(spl, 4),
        final_distance_m=round(math.dist(tuple(xy[-1]), scenario.goal), 4),
        wall_contacts=trace.wall_contacts,
        approach_fraction=share(Mode.APPROACH),
        search_fraction=share(Mode.SEARCH),
        plan_fraction=share(Mode.FOLLOW),
        plans=plans,
        wall_time_s=round(trace.wall_s, 4),
        real_time_factor=round(trace.end_s / trace.wall_s, 3) if trace.wall_s > 0 else 0.0,
    )


def _touching(data: mujoco.MjData, walls: frozenset[int], robot: frozenset[int]) -> bool:
    n = data.ncon
    if n == 0:
        return False
    return any(
        (g1 in walls and g2 in robot) or (g2 in walls and g1 in robot)
        for g1, g2 in data.contact.geom[:n].tolist()
    )
