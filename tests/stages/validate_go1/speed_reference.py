"""Inputs of the speed work's sameness tests, and the saved outputs they are held to.

``python -m tests.stages.validate_go1.speed_reference`` writes ``data/speed_reference.npz`` from the code
as it stands: it was run on the per-leg float gait and the episode loop before they were vectorised and
trimmed (issue 18, speed), so the tests compare the new code against the old code's numbers.
``python -m tests.stages.validate_go1.speed_reference policy`` writes ``data/speed_reference_policy.npz``:
the same scenario walked by the policy navigator on a small saved sightings policy (``data/speed_policy``,
5 epochs on 16 synthetic walkers: the ``small_policy`` fixture's), run on the code before the search, map,
scan, light-memory and exit-mass speed work (commit ``51aadcd``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import mujoco
import numpy as np

from stages.common.nav.policy import Policy
from stages.validate_go1.baselines import make_controller
from stages.validate_go1.episode import Trace, run_episode
from stages.validate_go1.gait import GaitController, Measurement
from stages.validate_go1.go1_constants import HOME_JOINTS
from stages.validate_go1.mapping import RangeScanner
from stages.validate_go1.model import resolve_go1
from stages.validate_go1.navigator import Navigator, PolicyNavigator
from stages.validate_go1.occupancy import Occupancy
from stages.validate_go1.scenarios import LightOrbit, Push, Scenario
from stages.validate_go1.scene import SceneSpec, build_scene
from stages.validate_go1.sensing import LightSensor

REFERENCE = Path(__file__).parent / "data" / "speed_reference.npz"
POLICY_REFERENCE = Path(__file__).parent / "data" / "speed_reference_policy.npz"
SPEED_POLICY = Path(__file__).parent / "data" / "speed_policy"
GAIT_TICKS = 800
EPISODE_S = 8.0
POLICY_EPISODE_S = 12.0  # long enough to ask for the stop point's exit mass (three times)


def gait_inputs() -> list[tuple[tuple[float, float, float], Measurement]]:
    """A command sequence (segments of random targets past the limits, stops and turns) with noisy
    measurements around it: what :class:`GaitController.step` is fed, tick by tick."""
    rng = np.random.default_rng(18)
    out: list[tuple[tuple[float, float, float], Measurement]] = []
    target = (0.0, 0.0, 0.0)
    for k in range(GAIT_TICKS):
        if k % 60 == 0:
            stop = rng.random() < 0.3
            target = (0.0, 0.0, 0.0) if stop else tuple(rng.uniform(-1.0, 1.0, 3) * (0.8, 0.4, 1.3))
        v = rng.normal(0.0, 0.05, 3) + 0.8 * np.asarray(target)
        joints = HOME_JOINTS + rng.normal(0.0, 0.15, 12)
        roll, pitch, dz = rng.normal(0.0, (0.05, 0.05, 0.01))
        m = Measurement(
            float(v[0]), float(v[1]), float(v[2]), float(roll), float(pitch), 0.28 + dz, joints.tolist()
        )
        out.append(((float(target[0]), float(target[1]), float(target[2])), m))
    return out


def gait_targets() -> np.ndarray:
    """The gait's joint targets (GAIT_TICKS, 12) over :func:`gait_inputs`."""
    gait = GaitController()
    return np.array([np.asarray(gait.step(c, m), dtype=float) for c, m in gait_inputs()])


def episode_scenario() -> Scenario:
    """A short episode that passes through every part of the loop: a blinking circling light, a push,
    a box and a wall close by (the monitor's contact checks)."""
    return Scenario(
        "speed-reference",
        (6.0, 5.0),
        (-2.5, -1.0, 0.45),
        (1.2, 0.8),
        orbit=LightOrbit(0.9, speed_rad_s=0.8, phase_rad=0.4, jitter_m=0.1, visible_fraction=0.7),
        pushes=(Push(2.0, (0.0, 40.0), 0.15),),
        obstacles=((0.0, -1.4, 0.3, 0.3),),
        friction_scale=0.9,
        trunk_mass_delta=0.5,
    )


def episode_trace(controller: str = "circle_fit") -> Trace:
    """The ``controller``'s trace of :func:`episode_scenario`, seeds fixed: the circle_fit navigator for
    EPISODE_S, or ``policy`` (the policy navigator on :data:`SPEED_POLICY`) for POLICY_EPISODE_S."""
    s = episode_scenario()
    scene = build_scene(
        resolve_go1("builtin"), SceneSpec(s.room_size, s.light_at(0.0), s.goal, s.goal_radius, s.obstacles)
    )
    scene.randomise(s.friction_scale, s.trunk_mass_delta)
    if controller == "circle_fit":
        nav: Navigator | PolicyNavigator = Navigator(Occupancy(s.room_size), s.start[:2], "circle_fit")
    else:
        made = make_controller("policy", s, Policy.load(SPEED_POLICY), np.random.default_rng(2))
        assert isinstance(made, PolicyNavigator)
        nav = made
    return run_episode(
        scene,
        mujoco.MjData(scene.model),
        s,
        nav,
        gait=GaitController(),
        sensor=LightSensor(scene, np.random.default_rng(0)),
        timeout_s=EPISODE_S if controller == "circle_fit" else POLICY_EPISODE_S,
        scanner=RangeScanner(scene, np.random.default_rng(1)),
    )


def trace_arrays(trace: Trace) -> dict[str, np.ndarray]:
    """A trace's records as arrays (modes as their index in sorted order of names)."""
    return {
        "pose": np.array(trace.pose, dtype=float),
        "body": np.array([[t, *p] for t, p in trace.body], dtype=float),
        "commands": np.array([c[:4] for c in trace.commands], dtype=float),
        "modes": np.array([c[4] for c in trace.commands]),
        "readings": np.array(trace.readings, dtype=float),
        "light": np.array(trace.light, dtype=float),
        "counts": np.array([trace.wall_contacts, len(trace.plan_times)]),
        "outcome": np.array(trace.outcome.value),
    }


def main(argv: list[str]) -> int:
    REFERENCE.parent.mkdir(parents=True, exist_ok=True)
    if argv == ["policy"]:
        arrays = {f"trace_{k}": v for k, v in trace_arrays(episode_trace("policy")).items()}
        np.savez_compressed(POLICY_REFERENCE, **arrays)
        print(f"wrote {POLICY_REFERENCE}")
        return 0
    arrays = {f"trace_{k}": v for k, v in trace_arrays(episode_trace()).items()}
    np.savez_compressed(REFERENCE, gait=gait_targets(), **arrays)
    print(f"wrote {REFERENCE}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
