"""One validation episode: the Go1 walks under a controller until success, a fall or the timeout.

The loop runs the physics at the model's step (2 ms), the gait every ``control_dt`` (10 ms, 5 steps per
``mj_step(..., nstep=5)`` call) and the controller with a fresh light reading every ``decide_dt``
(100 ms). It ends on

- success: the trunk's planar position within ``goal_radius`` of the goal centre;
- fall: the trunk below ``FALL_HEIGHT`` or its up axis tilted more than ``FALL_TILT`` from vertical;
- timeout: ``timeout_s`` simulated seconds.

Metrics: ``spl = success * l_opt / max(l_opt, l)`` with ``l_opt = max(0, |goal - start| - goal_radius)``
(the straight line to the goal circle) and ``l`` the trunk's planar path length; wall contacts are the
number of times a robot geom starts touching a wall or obstacle; the real-time factor is simulated
seconds per wall-clock second of the loop.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import mujoco
import numpy as np

from stages.validate_go1.gait import GaitController, Measurement, Twist
from stages.validate_go1.scenarios import Scenario
from stages.validate_go1.scene import Scene
from stages.validate_go1.sensing import LightReading, LightSensor

__all__ = ["FALL_HEIGHT", "FALL_TILT", "Controller", "EpisodeResult", "Trace", "run_episode"]

FALL_HEIGHT = 0.15  # m
FALL_TILT = 0.8  # rad
_COS_FALL = math.cos(FALL_TILT)


class Controller(Protocol):
    """Turns a pose and a light reading into a velocity command (called every ``decide_dt``)."""

    mode: str
    plans: list[np.ndarray]

    def command(self, x: float, y: float, yaw: float, reading: LightReading) -> Twist: ...


@dataclass
class Trace:
    """What the recorder writes: poses at ``record_dt``, commands and readings at ``decide_dt``."""

    pose: list[tuple[float, float, float, float, float]] = field(default_factory=list)  # t, x, y, z, yaw
    commands: list[tuple[float, float, float, float, str]] = field(
        default_factory=list
    )  # t, vx, vy, wz, mode
    readings: list[tuple[float, bool, float, float]] = field(
        default_factory=list
    )  # t, visible, bearing, range
    plan_times: list[float] = field(default_factory=list)  # when each of the controller's plans was made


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
    approach_fraction: float  # share of the path walked by the close-in controller
    plans: int
    wall_time_s: float
    real_time_factor: float

    @property
    def success(self) -> bool:
        return self.outcome == "success"


def _measure(data: mujoco.MjData) -> tuple[Measurement, float]:
    w, x, y, z = data.qpos[3:7].tolist()
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    v0, v1, _, _, _, wz = data.qvel[:6].tolist()
    c, s = math.cos(yaw), math.sin(yaw)
    meas = Measurement(
        c * v0 + s * v1, -s * v0 + c * v1, wz, roll, pitch, float(data.qpos[2]), data.qpos[7:19].tolist()
    )
    return meas, yaw


def run_episode(
    scene: Scene,
    data: mujoco.MjData,
    scenario: Scenario,
    controller: Controller,
    *,
    controller_name: str,
    gait: GaitController,
    sensor: LightSensor,
    timeout_s: float,
    record_dt: float = 0.05,
    decide_dt: float = 0.1,
    step: Callable[..., None] = mujoco.mj_step,
) -> tuple[EpisodeResult, Trace]:
    """Run one episode from the scenario's start (the caller randomised the model). ``step`` advances
    the physics, ``step(model, data, nstep=k)``: the benchmark passes a timed ``mujoco.mj_step``."""
    model = scene.model
    scene.reset(data, scenario.start, gait.params.height)
    gait.reset()
    nstep = max(1, round(gait.params.control_dt / model.opt.timestep))
    tick_dt = nstep * model.opt.timestep
    decide_every = max(1, round(decide_dt / tick_dt))
    record_every = max(1, round(record_dt / tick_dt))
    gx, gy = scenario.goal
    r2 = scenario.goal_radius**2
    hx, hy = scenario.room_size[0] / 2 - 0.6, scenario.room_size[1] / 2 - 0.6
    walls, robot = scene.walls, scene.robot_geoms
    push = scenario.push
    trace = Trace()
    x0, y0 = scenario.start[0], scenario.start[1]
    px, py = x0, y0
    path = approach_path = 0.0
    touching, contacts = False, 0
    command: Twist = (0.0, 0.0, 0.0)
    outcome, t_goal = "timeout", None
    n_ticks = math.ceil(timeout_s / tick_dt)
    wall0 = time.perf_counter()
    for tick in range(n_ticks):
        meas, yaw = _measure(data)
        t = tick * tick_dt
        x, y = float(data.qpos[0]), float(data.qpos[1])
        if tick % decide_every == 0:
            reading = sensor.read(data, x, y, yaw)
            command = controller.command(x, y, yaw, reading)
            if len(controller.plans) > len(trace.plan_times):
                trace.plan_times.append(t)
            trace.commands.append((t, *command, controller.mode))
            trace.readings.append((t, reading.visible, reading.bearing, reading.range))
        if tick % record_every == 0:
            trace.pose.append((t, x, y, meas.height, yaw))
        if push is not None:
            active = push.time_s <= t < push.time_s + push.duration_s
            data.xfrc_applied[scene.trunk, :2] = push.force if active else (0.0, 0.0)
        data.ctrl[:12] = gait.step(command, meas)
        step(model, data, nstep=nstep)
        qx, qy = float(data.qpos[0]), float(data.qpos[1])
        step_len = math.hypot(qx - px, qy - py)
        path += step_len
        if controller.mode == "approach":
            approach_path += step_len
        px, py = qx, qy
        if abs(qx) > hx or abs(qy) > hy or scenario.obstacles:
            now = _touching(data, walls, robot)
            contacts += int(now and not touching)
            touching = now
        if (qx - gx) ** 2 + (qy - gy) ** 2 < r2:
            outcome, t_goal = "success", (tick + 1) * tick_dt
            break
        up = 1.0 - 2.0 * (data.qpos[4] ** 2 + data.qpos[5] ** 2)
        if data.qpos[2] < FALL_HEIGHT or up < _COS_FALL:
            outcome = "fall"
            break
    wall_s = time.perf_counter() - wall0
    sim_s = float(data.time)
    meas, yaw = _measure(data)
    trace.pose.append((sim_s, float(data.qpos[0]), float(data.qpos[1]), meas.height, yaw))
    shortest = max(0.0, math.dist((x0, y0), (gx, gy)) - scenario.goal_radius)
    spl = shortest / max(shortest, path, 1e-9) if outcome == "success" else 0.0
    result = EpisodeResult(
        scenario=scenario.name,
        controller=controller_name,
        outcome=outcome,
        sim_time_s=round(sim_s, 4),
        time_to_goal_s=None if t_goal is None else round(t_goal, 4),
        path_length_m=round(path, 4),
        shortest_m=round(shortest, 4),
        spl=round(spl, 4),
        final_distance_m=round(math.dist((px, py), (gx, gy)), 4),
        wall_contacts=contacts,
        approach_fraction=round(approach_path / path, 4) if path > 0 else 0.0,
        plans=len(controller.plans),
        wall_time_s=round(wall_s, 4),
        real_time_factor=round(sim_s / wall_s, 3) if wall_s > 0 else 0.0,
    )
    return result, trace


def _touching(data: mujoco.MjData, walls: frozenset[int], robot: frozenset[int]) -> bool:
    n = data.ncon
    if n == 0:
        return False
    return any(
        (g1 in walls and g2 in robot) or (g2 in walls and g1 in robot)
        for g1, g2 in data.contact.geom[:n].tolist()
    )
