"""``run(config) -> Result``: every scenario under the policy and the baselines, then the report.

Per scenario (a work item of ``stages.common.runner.executor``: a process pool by default) the scene is
compiled once and randomised by the scenario (friction, trunk mass); each controller runs one episode on it,
with its own seeded generator ``default_rng([seed, scenario index, controller index])``.
A finished scenario is written to ``REPORT/scenarios/<name>.json`` with a fingerprint of everything its
results depend on (the policy's file hashes, the scenario, the controllers, seed, timeout, model source);
a rerun keeps files whose fingerprint matches and runs the rest, so an interrupted validation continues
where it stopped.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from tqdm import tqdm

from stages.common.io.atomic import atomic_write_json, canonical_json, remove_stale_temporaries
from stages.common.io.hashing import sha256_bytes, sha256_file
from stages.common.io.lock import output_lock
from stages.common.nav.policy import POLICY_FILE, Policy
from stages.common.runner.executor import ExecutorSpec, map_ordered
from stages.validate_go1.baselines import make_controller
from stages.validate_go1.bridge.remote import bridged
from stages.validate_go1.camera import CameraSensor, make_sensor
from stages.validate_go1.config import Go1Config, episode_timeout
from stages.validate_go1.episode import Controller, run_episode, score
from stages.validate_go1.errors import ScenarioError
from stages.validate_go1.gait import GaitController
from stages.validate_go1.humans import HumanTrial, human_trials
from stages.validate_go1.likeness import path_distances
from stages.validate_go1.mapping import RangeScanner
from stages.validate_go1.model import RobotModel, resolve_go1
from stages.validate_go1.recorder import write_run
from stages.validate_go1.report import write_report
from stages.validate_go1.scenarios import Scenario, load_scenarios
from stages.validate_go1.scene import SceneSpec, build_scene
from stages.validate_go1.sensing import view_of
from stages.validate_go1.suite import default_suite
from stages.validate_go1.threads import one_blas_thread

__all__ = ["CODE_VERSION", "Result", "run"]

CODE_VERSION = "go1-validation/6"  # bump when results of the same inputs change


@dataclass(frozen=True)
class Result:
    """What a validation run produced."""

    out: Path
    summary: dict[str, Any]
    ran: int  # scenarios simulated in this call
    kept: int  # scenarios kept from an earlier run


@dataclass(frozen=True)
class _Job:
    index: int
    scenario: Scenario
    policy: Path
    robot: RobotModel
    controllers: tuple[str, ...]
    seed: int
    timeout_s: float
    out: Path
    record: bool
    fingerprint: str
    human: HumanTrial | None = None
    ablate: str = "none"
    sensor: str = "geometric"
    bridge: str = "none"
    dds_domain: int = 42
    chance_timeout_s: float | None = None


def _run_job(job: _Job) -> dict[str, Any]:
    """Simulate one scenario under every controller and write its record (runs in a worker)."""
    s = job.scenario
    policy = Policy.load(job.policy)
    scene = build_scene(
        job.robot, SceneSpec(s.room_size, s.light_at(0.0), s.goal, s.goal_radius, s.obstacles)
    )
    scene.randomise(s.friction_scale, s.trunk_mass_delta)
    data = mujoco.MjData(scene.model)
    record: dict[str, Any] = {
        "name": s.name,
        "fingerprint": job.fingerprint,
        "scenario": s.to_dict(),
        "results": {},
        "paths": {},
        "plans": [],
        "likeness": {},
    }
    if job.human is not None:
        record["human"] = {
            "episode": job.human.episode_id,
            "path": [list(p) for p in job.human.path[::3]],
            **job.human.record(),
        }
    for k, name in enumerate(job.controllers):
        rng = np.random.default_rng([job.seed, job.index, k])
        sensor = make_sensor(job.sensor, scene, rng, view_of(policy))  # the policy's own field of view
        view = getattr(sensor, "view", None)
        options: dict[str, Any] = {
            "view": (math.radians(view.half_angle_deg), float(view.max_range_m or 20.0))
            if view
            else (math.pi, 20.0),
            "ablate": job.ablate,
            "seed": job.seed * 1000 + job.index,
        }
        controller: Controller = make_controller(name, s, policy, rng, **options)
        with bridged(  # --bridge dds: the same controller as a ROS 2 node in its own process
            job.bridge,
            controller,
            s,
            name=name,
            options=options,
            policy=job.policy,
            data=data,
            domain_id=job.dds_domain,
            out=job.out,
            record=job.record,
        ) as controller:
            trace = run_episode(
                scene,
                data,
                s,
                controller,
                gait=GaitController(),
                sensor=sensor,
                timeout_s=episode_timeout(
                    name, s.timeout_s, job.timeout_s, job.chance_timeout_s, job.human is not None
                ),
                scanner=RangeScanner(scene, np.random.default_rng([job.seed, job.index, k, 1])),
            )
        if isinstance(sensor, CameraSensor):
            record.setdefault("camera", {})[name] = sensor.stats.to_dict()
            sensor.close()
        result = score(trace, s, name, len(controller.plans))
        if job.record:
            write_run(job.out / "episodes" / f"{s.name}__{name}.mcap", s, result, trace, controller.plans)
        record["results"][name] = asdict(result)
        record["paths"][name] = [[round(x, 3), round(y, 3)] for _, x, y, _, _ in trace.pose[::4]]
        if job.human is not None:
            robot_path = np.asarray([(x, y) for _, x, y, _, _ in trace.pose])
            record["likeness"][name] = path_distances(robot_path, np.asarray(job.human.path))
        if name == "policy":
            record["plans"] = [np.round(p, 3).tolist() for p in controller.plans]
            record["plan_times"] = [round(t, 3) for t in trace.plan_times]
    if job.human is None:
        del record["likeness"]
    atomic_write_json(job.out / "scenarios" / f"{s.name}.json", record)
    return record


def _fingerprint(
    policy_digest: str, scenario: Scenario, config: Go1Config, robot: RobotModel, human: HumanTrial | None
) -> str:
    return sha256_bytes(
        canonical_json(
            {
                "code": CODE_VERSION,
                "policy": policy_digest,
                "scenario": scenario.to_dict(),
                "human": None
                if human is None
                else [human.episode_id, [list(p) for p in human.path], human.record()],
                "controllers": list(_controllers(config, human)),
                "seed": config.seed,
                "timeout_s": config.timeout_s,
                **(
                    {"chance_timeout_s": config.chance_timeout_s}
                    if config.chance_timeout_s is not None
                    else {}
                ),
                "model": robot.source,
                "ablate_reward": config.ablate_reward,
                "sensor": config.sensor,
                **({"bridge": config.bridge} if config.bridge != "none" else {}),
            }
        ).encode()
    )


def _controllers(config: Go1Config, human: HumanTrial | None) -> tuple[str, ...]:
    """The controllers of a scenario: all of them, or on a human trial the policy and ``human_baselines``."""
    return config.controllers if human is None else config.human_controllers


def _kept(
    out: Path, name: str, fingerprint: str, config: Go1Config, controllers: tuple[str, ...]
) -> dict[str, Any] | None:
    """The earlier record of scenario ``name`` if its fingerprint matches and, when recording, every
    controller's MCAP is there; else None (the scenario runs again)."""
    try:
        record: dict[str, Any] = json.loads((out / "scenarios" / f"{name}.json").read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    if not isinstance(record, dict) or record.get("fingerprint") != fingerprint:
        return None
    if config.record and not all((out / "episodes" / f"{name}__{c}.mcap").is_file() for c in controllers):
        return None
    return record


def run(config: Go1Config) -> Result:
    """Validate ``config.policy`` on the Go1 and write the report to ``config.out``."""
    policy = Policy.load(config.policy)  # refuses a tampered or foreign artifact before any work
    digest = sha256_file(config.policy / POLICY_FILE)
    scenarios = (
        load_scenarios(config.scenarios)
        if config.scenarios
        else default_suite(config.seed, config.suite_size, config.hidden_size)
    )
    training = policy.meta.get("training")
    trials = human_trials(config.humans, config.human_trials, training) if config.humans else []
    humans: dict[str, HumanTrial] = {t.scenario.name: t for t in trials}
    clash = sorted(set(humans) & {s.name for s in scenarios})
    if clash:
        raise ScenarioError(f"{config.scenarios}: scenario names {clash} clash with the human trials' names")
    scenarios += [t.scenario for t in trials]
    robot = resolve_go1(config.model, config.menagerie_root, config.menagerie_cache)
    with output_lock(config.out):
        remove_stale_temporaries(config.out)
        records: list[dict[str, Any] | None] = []
        jobs: list[_Job] = []
        for i, s in enumerate(scenarios):
            fp = _fingerprint(digest, s, config, robot, humans.get(s.name))
            controllers = _controllers(config, humans.get(s.name))
            kept = _kept(config.out, s.name, fp, config, controllers) if config.resume else None
            records.append(kept)
            if kept is None:
                jobs.append(
                    _Job(
                        i,
                        s,
                        config.policy,
                        robot,
                        controllers,
                        config.seed,
                        config.timeout_s,
                        config.out,
                        config.record,
                        fp,
                        humans.get(s.name),
                        config.ablate_reward,
                        config.sensor,
                        config.bridge,
                        config.dds_domain,
                        config.chance_timeout_s,
                    )
                )
        bar = tqdm(
            total=len(jobs), desc="go1 scenarios", unit="scenario", disable=not config.progress or not jobs
        )
        spec = ExecutorSpec(config.executor, min(config.workers, max(1, len(jobs))), retries=0)
        with one_blas_thread():  # each worker process: one BLAS thread (threads.py)
            done = iter(
                map_ordered(_run_job, jobs, spec, progress=bar.update, describe=lambda j: j.scenario.name)
            )
        bar.close()
        full = [r if r is not None else next(done) for r in records]
        summary = write_report(config.out, full, policy, robot, config)
    return Result(config.out, summary, ran=len(jobs), kept=len(scenarios) - len(jobs))
