"""Fixtures of the Go1 validation tests: the built-in robot, a scene factory, a small trained policy."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np
import pytest

from stages.common.nav.belief import CueSpec
from stages.common.nav.mdp import Grid
from stages.validate_go1.model import RobotModel, resolve_go1
from stages.validate_go1.scenarios import Scenario
from stages.validate_go1.scene import Scene, SceneSpec, build_scene


@pytest.fixture(scope="session")
def builtin_robot() -> RobotModel:
    return resolve_go1("builtin")


@pytest.fixture
def make_scene(builtin_robot: RobotModel) -> Callable[[Scenario], tuple[Scene, mujoco.MjData]]:
    def make(s: Scenario) -> tuple[Scene, mujoco.MjData]:
        scene = build_scene(
            builtin_robot, SceneSpec(s.room_size, s.light_at(0.0), s.goal, s.goal_radius, s.obstacles)
        )
        scene.randomise(s.friction_scale, s.trunk_mass_delta)
        return scene, mujoco.MjData(scene.model)

    return make


def scenario(name: str = "t", start=(0.0, 0.0, 0.0), goal=(2.5, 0.0), **kw) -> Scenario:
    """A small test scenario: by default the light 0.15 m beside the goal, 0.6 m up."""
    if "orbit" not in kw:
        kw.setdefault("light", (goal[0], goal[1] + 0.15, 0.6))
    return Scenario(name, kw.pop("room_size", (10.0, 10.0)), tuple(start), tuple(goal), **kw)


class LinePlanner:
    """Stand-in for the policy: cells on the straight line from the start to the cue's centre, every 0.5 m."""

    cue_spec = CueSpec()
    grid = Grid((10.0, 10.0))

    def __init__(self) -> None:
        self.calls = 0
        self.blocked: np.ndarray | None = None

    def set_blocked(self, blocked: np.ndarray) -> None:
        self.blocked = blocked  # a straight line ignores them

    def plan(self, start_xy: np.ndarray, seen, now: float) -> np.ndarray:
        self.calls += 1
        start, goal = np.asarray(start_xy, float), seen.cue(now).point("centre")[0]
        n = max(1, int(np.linalg.norm(goal - start) / 0.5))
        return start + (goal - start) * (np.arange(n + 1)[:, None] / n)


@pytest.fixture(scope="module")
def small_policy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A really (if briefly: 5 epochs on 16 synthetic walkers) trained policy artifact, exported as
    ``miracle export`` does, from the training engineer's fixture."""
    from stages.export.artifact import export_policy  # noqa: PLC0415 - only these tests need torch
    from tests.stages.common.nav.policy_fixtures import make_run  # noqa: PLC0415

    root = tmp_path_factory.mktemp("go1_policy")
    export_policy(make_run(root, epochs=5, n_episodes=16), root / "policy")
    return root / "policy"
