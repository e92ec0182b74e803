"""Go1 validation speed: simulated seconds per wall second of a validation episode, next to bare
``mj_step`` on the same compiled model, in one process.

The episode is the default suite's first hidden-goal scenario (the light circling the goal) under the
policy navigator (gait at 100 Hz, light sensing, cue and planning at 10 Hz, recording at 20 Hz, contact
checks), with the policy artifact at ``$POLICY`` or ``out/policy`` when present, else the circle-fit
baseline (named in the row).

Two peers, both plain ``mujoco.mj_step`` on the same model:

- *same states*: the physics alone, timed inside the same episode (``run_episode(step=...)`` with a timed
  ``mj_step``), so the ratio is the share of the episode's wall time spent in MuJoCo, the number the
  target (>= 0.5) is about. A trotting Go1 has more, and livelier, contacts than a standing one, so its
  steps cost more.
- *standing*: a loop of ``mj_step`` with the robot standing under its home targets, for scale (no target).

Each is timed three times, interleaved, and the best kept (the machine is shared). The real-time factor
target is >= 10x.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import mujoco
import numpy as np

from bench.rows import Row
from stages.common.nav.policy import Policy
from stages.validate_go1.baselines import make_controller
from stages.validate_go1.episode import run_episode
from stages.validate_go1.gait import GaitController
from stages.validate_go1.go1_constants import HOME_JOINTS
from stages.validate_go1.model import resolve_go1
from stages.validate_go1.scenarios import Scenario
from stages.validate_go1.scene import Scene, SceneSpec, build_scene
from stages.validate_go1.sensing import LightSensor
from stages.validate_go1.suite import default_suite

STANDING_STEPS = 20_000
EPISODE_S = 20.0


def _standing_rate(scene: Scene, start: tuple[float, float, float]) -> float:
    data = mujoco.MjData(scene.model)
    scene.reset(data, start)
    data.ctrl[:12] = HOME_JOINTS
    step, model = mujoco.mj_step, scene.model
    t0 = time.perf_counter()
    for _ in range(STANDING_STEPS):
        step(model, data)
    return STANDING_STEPS * model.opt.timestep / (time.perf_counter() - t0)


def _episode_rates(scene: Scene, scenario: Scenario, policy: Policy | None) -> tuple[float, float, str]:
    """(episode sim rate, mj_step-only sim rate in the same episode, outcome)."""
    spent = [0.0]

    def timed_step(model: mujoco.MjModel, data: mujoco.MjData, nstep: int = 1) -> None:
        t0 = time.perf_counter()
        mujoco.mj_step(model, data, nstep=nstep)
        spent[0] += time.perf_counter() - t0

    data = mujoco.MjData(scene.model)
    rng = np.random.default_rng(0)
    nav = make_controller("policy" if policy else "circle_fit", scenario, policy, rng)  # type: ignore[arg-type]
    trace = run_episode(
        scene,
        data,
        scenario,
        nav,
        gait=GaitController(),
        sensor=LightSensor(scene, rng),
        timeout_s=EPISODE_S,
        step=timed_step,
    )
    return trace.end_s / trace.wall_s, trace.end_s / spent[0], trace.outcome.value


def run() -> list[Row]:
    folder = Path(os.environ.get("POLICY", "out/policy"))
    policy = Policy.load(folder) if (folder / "policy.json").is_file() else None
    scenario = default_suite(0, n_static=0, n_hidden=1)[0]
    root = os.environ.get("MENAGERIE_ROOT")
    robot = resolve_go1("auto", Path(root) if root else None)
    scene = build_scene(
        robot, SceneSpec(scenario.room_size, scenario.light_at(0.0), scenario.goal, scenario.goal_radius)
    )
    ours = physics = standing = 0.0
    outcome = ""
    for _ in range(3):
        standing = max(standing, _standing_rate(scene, scenario.start))
        rate, bare, outcome = _episode_rates(scene, scenario, policy)
        if rate > ours:
            ours, physics = rate, bare
    who = f"policy {folder}" if policy else "circle-fit baseline (no policy artifact found)"
    note = f"{robot.source} Go1, {who}, episode {outcome}"
    return [
        Row("go1", "episode sim rate", "sim s/wall s", ours, "bare mj_step, same states", physics, target=0.5,
            note=note),
        Row("go1", "episode sim rate", "sim s/wall s", ours, "bare mj_step, standing", standing,
            note="for scale: standing contacts are cheaper than trotting ones"),
        Row("go1", "episode real-time factor", "x", ours, "real time", 1.0, target=10.0, note=note),
    ]  # fmt: skip
