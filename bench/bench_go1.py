"""Go1 validation speed, each beside a named peer in the same process, on one core.

Episode rates are simulated seconds per CPU second of this process (``time.process_time``: "per core",
and steady on a shared machine, where wall time also counts the time other processes held the core).

- *Real-time factor on the demo suite*: simulated seconds per CPU second of the policy's episodes on the
  first ``SUITE`` hidden-goal scenarios of the default suite (seed 0: rooms with and without boxes,
  pushes, a blinking light), each up to ``EPISODE_S`` simulated seconds, everything the validation runs per
  episode included (gait at 100 Hz, light sensing, range scans and the map, cue, decisions and search at
  10 Hz, a sightings policy's new plans at its decision epochs, recording at 20 Hz, the monitor's contact
  checks). Peer: real time. Target >= 30x. ``python -m bench.go1_parts`` says where the CPU goes.
- *Same states*: the same episodes' MuJoCo stepping alone, timed inside them (``run_episode(step=...)``
  with a timed ``mj_step``): the ratio is the share of the episode's CPU time spent in the physics.
  Target >= 0.6.
- *Standing*: a loop of ``mj_step`` with the robot standing under its home targets, for scale (a trotting
  Go1 has more, livelier contacts, so its steps cost more).
- *Cue update*: one tick's cue with ``SIGHTINGS`` sightings seen (a 60 s episode's at 10 Hz), by the
  robot's incremental observation stream (``Observations.add`` + ``cue``) against the batch refit of
  every sighting (``cue_at(observe(...))``, what the robot did before). No target: the ratio is the gain.
- *Camera reading*: wall milliseconds per reading of ``--sensor camera`` (one rendered frame, EGL)
  against the geometric sensor's, over the same poses, with the camera's detection agreement and errors in
  the note. No target: the ratio says what the camera costs.

The policy artifact is ``$POLICY`` or ``out/policy`` when present, else the circle-fit baseline (named in
the rows). Everything runs in one spawned process with one BLAS thread, as the validation's workers do
(``stages/validate_go1/threads.py``). Each timing is repeated three times, interleaved, and the best
kept (the machine is shared).
"""

from __future__ import annotations

import math
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import mujoco
import numpy as np

from bench.rows import Row
from stages.common.nav.belief import CueSpec, cue_at, observe
from stages.common.nav.policy import Policy
from stages.validate_go1.baselines import make_controller
from stages.validate_go1.camera import CameraSensor
from stages.validate_go1.episode import run_episode
from stages.validate_go1.errors import Go1ConfigError
from stages.validate_go1.gait import GaitController
from stages.validate_go1.go1_constants import HOME_JOINTS
from stages.validate_go1.mapping import RangeScanner
from stages.validate_go1.model import RobotModel, resolve_go1
from stages.validate_go1.observations import Observations
from stages.validate_go1.scenarios import Scenario
from stages.validate_go1.scene import Scene, SceneSpec, build_scene
from stages.validate_go1.sensing import LightSensor
from stages.validate_go1.suite import default_suite
from stages.validate_go1.threads import one_blas_thread

SUITE = 4
EPISODE_S = 30.0
STANDING_STEPS = 20_000
SIGHTINGS = 600
CAMERA_READINGS = 60
REPEATS = 3


def _scene(robot: RobotModel, s: Scenario) -> Scene:
    scene = build_scene(robot, SceneSpec(s.room_size, s.light_at(0.0), s.goal, s.goal_radius, s.obstacles))
    scene.randomise(s.friction_scale, s.trunk_mass_delta)
    return scene


def _standing_rate(scene: Scene, start: tuple[float, float, float]) -> float:
    data = mujoco.MjData(scene.model)
    scene.reset(data, start)
    data.ctrl[:12] = HOME_JOINTS
    step, model = mujoco.mj_step, scene.model
    t0 = time.process_time()
    for _ in range(STANDING_STEPS):
        step(model, data)
    return STANDING_STEPS * model.opt.timestep / (time.process_time() - t0)


def _episode(scene: Scene, s: Scenario, policy: Policy | None) -> tuple[float, float, float, str]:
    """(simulated s, CPU s, CPU s inside mj_step, outcome) of one episode as the validation runs it."""
    spent = [0.0]

    def timed_step(model: mujoco.MjModel, data: mujoco.MjData, nstep: int = 1) -> None:
        t0 = time.process_time()
        mujoco.mj_step(model, data, nstep=nstep)
        spent[0] += time.process_time() - t0

    rng = np.random.default_rng(0)
    sensor = LightSensor(scene, rng)
    view = (math.radians(sensor.view.half_angle_deg), float(sensor.view.max_range_m or 20.0))
    name = "policy" if policy else "circle_fit"
    nav = make_controller(name, s, policy, rng, view=view)  # type: ignore[arg-type]
    cpu0 = time.process_time()
    trace = run_episode(
        scene,
        mujoco.MjData(scene.model),
        s,
        nav,
        gait=GaitController(),
        sensor=sensor,
        timeout_s=EPISODE_S,
        scanner=RangeScanner(scene, np.random.default_rng(1)),
        step=timed_step,
    )
    return trace.end_s, time.process_time() - cpu0, spent[0], trace.outcome.value


def _cue_times() -> tuple[float, float]:
    """CPU seconds per tick's cue with SIGHTINGS seen: (incremental, batch refit)."""
    rng = np.random.default_rng(0)
    t = 0.1 * np.arange(SIGHTINGS)
    xy = np.stack([np.cos(t), np.sin(t)], axis=1) * 1.5 + rng.normal(0, 0.05, (SIGHTINGS, 2))
    obs = Observations(CueSpec())
    for k in range(SIGHTINGS - 1):
        obs.add(float(t[k]), *xy[k])
    n = 200
    t0 = time.process_time()
    for k in range(n):  # add one, then the cue: what a tick with a sighting costs
        obs.add(float(t[-1]) + k, *xy[-1])
        obs.cue(float(t[-1]) + k)
    incremental = (time.process_time() - t0) / n
    t0 = time.process_time()
    for k in range(n):
        cue_at(observe(t, xy), float(t[-1]) + k, CueSpec())
    return incremental, (time.process_time() - t0) / n


def _camera(robot: RobotModel, s: Scenario) -> tuple[float, float, dict[str, object]] | None:
    """(camera s per reading, geometric s per reading, the camera's stats) over poses round the room."""
    scene = _scene(robot, s)
    try:
        camera = CameraSensor(scene)
    except Go1ConfigError:
        return None
    geometric = LightSensor(scene, np.random.default_rng(0))
    data = mujoco.MjData(scene.model)
    rng = np.random.default_rng(0)
    hx, hy = s.room_size[0] / 2 - 0.5, s.room_size[1] / 2 - 0.5
    poses = [
        (rng.uniform(-hx, hx), rng.uniform(-hy, hy), rng.uniform(-math.pi, math.pi))
        for _ in range(CAMERA_READINGS)
    ]
    lights = [s.light_at(0.37 * k) for k in range(CAMERA_READINGS)]
    cam_s = geo_s = 0.0
    for pose, light in zip(poses, lights, strict=True):
        scene.reset(data, pose)
        data.mocap_pos[scene.light_mocap] = light
        t0 = time.perf_counter()
        camera.read(data, pose[0], pose[1], pose[2])
        t1 = time.perf_counter()
        geometric.read(data, pose[0], pose[1], pose[2])
        cam_s, geo_s = cam_s + t1 - t0, geo_s + time.perf_counter() - t1
    stats = camera.stats.to_dict()
    camera.close()
    return cam_s / CAMERA_READINGS, geo_s / CAMERA_READINGS, stats


def run() -> list[Row]:
    """Every timing in one spawned process with one BLAS thread, as the validation's workers run."""
    with one_blas_thread(), ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        return pool.submit(_measure).result()


def _measure() -> list[Row]:
    folder = Path(os.environ.get("POLICY", "out/policy"))
    policy = Policy.load(folder) if (folder / "policy.json").is_file() else None
    suite = default_suite(0, n_static=0, n_hidden=SUITE)
    root = os.environ.get("MENAGERIE_ROOT")
    robot = resolve_go1("auto", Path(root) if root else None)
    scenes = [_scene(robot, s) for s in suite]
    best = [(0.0, math.inf, math.inf, "")] * len(suite)
    standing = 0.0
    for _ in range(REPEATS):
        standing = max(standing, _standing_rate(scenes[0], suite[0].start))
        for k, (scene, s) in enumerate(zip(scenes, suite, strict=True)):
            got = _episode(scene, s, policy)
            if got[1] < best[k][1]:
                best[k] = got
    sim = sum(b[0] for b in best)
    cpu = sum(b[1] for b in best)
    physics = sum(b[2] for b in best)
    outcomes = ", ".join(f"{s.name} {b[3]}" for s, b in zip(suite, best, strict=True))
    who = f"policy {folder}" if policy else "circle-fit baseline (no policy artifact found)"
    note = f"{robot.source} Go1, {who}, {len(suite)} hidden-goal episodes ({outcomes})"
    cue = min((_cue_times() for _ in range(REPEATS)), key=lambda c: c[0])
    rows = [
        Row("go1", "demo-suite real-time factor", "x", sim / cpu, "real time", 1.0, target=30.0, note=note),
        Row("go1", "episode sim rate", "sim s/CPU s", sim / cpu, "bare mj_step, same states", sim / physics,
            target=0.6, note=note),
        Row("go1", "episode sim rate", "sim s/CPU s", sim / cpu, "bare mj_step, standing", standing,
            note="for scale: standing contacts are cheaper than trotting ones"),
        Row("go1", f"cue update, {SIGHTINGS} sightings", "s", cue[0], "batch refit of every sighting", cue[1],
            higher_is_better=False, note="Observations.add + cue vs cue_at(observe(all))"),
    ]  # fmt: skip
    camera = _camera(robot, suite[0])
    if camera is not None:
        cam_s, geo_s, stats = camera
        rows.append(
            Row("go1", "light reading (camera)", "s", cam_s, "geometric sensor (one ray)", geo_s,
                higher_is_better=False,
                note=f"{CAMERA_READINGS} poses: agreement {stats['detection_agreement']}, bearing error "
                f"{stats['bearing_abs_err_deg']} deg, range error {stats['range_abs_err_m']} m")
        )  # fmt: skip
    return rows
