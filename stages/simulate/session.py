"""One DeFINE session: a participant's training and test blocks, their results and the session log.

Timeline (``Time.time``, seconds since the application started): the session starts a few minutes to an
hour after launch; in the legacy build a trial starts on the frame the previous one ended (as in the
sample); the release build shows the scoreboard between trials (up to ``score_time``, skippable) and the
block's form after the training block. Per trial: training -> start at random among ``start_N``, all goals
shown (a fly circling each), the participant picks one (the true goal), ``distance`` to the nearest goal;
test -> walls removed, fly radius ``fly_test_radius``, one goal active at random (only its fly), fog if
``use_fog_in_test``, ``distance`` to it. Each fly moves as :mod:`stages.common.nav.stimulus` says, seeded as
ingest seeds its reconstruction (scenario label, session, trial, goal index, the logged start time), so
ingest writes the fly the participant saw. What the participant believed at the end of a trial is
remembered (:class:`~stages.simulate.perception.Memory`) and shapes later beliefs. The room is the
environment's ``room_size`` (square: width = depth), as DeFINE builds it. Each trial's ground truth is the
goal and the participant's strategy point (:meth:`~stages.simulate.strategy.Strategy.intended`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from stages.common.define.format import format_single
from stages.common.define.names import scenario_label
from stages.common.define.scoring import (
    final_distance,
    float_duration,
    legacy_score,
    path_length,
    release_score,
)
from stages.common.nav.stimulus import FlyPath, FlySpec, fly_path, fly_seed
from stages.simulate.motion import FrameClock, Locomotion
from stages.simulate.participant import Point, Traits, TrialContext
from stages.simulate.people import Operator
from stages.simulate.perception import Memory
from stages.simulate.settings import SessionSettings
from stages.simulate.strategy import CENTRE, Strategy
from stages.simulate.trial import TrialTrack, run_trial

__all__ = ["SessionRecord", "SessionSpec", "TrialResult", "float_duration", "simulate_session"]


@dataclass(frozen=True)
class SessionSpec:
    """Who, where and with which build and settings."""

    experiment: str
    ppid: str
    session_num: int
    build: str
    settings: SessionSettings
    details: dict[str, Any]
    notes: dict[str, Any]
    operator: Operator
    n_training: int
    n_testing: int
    strategy: Strategy = CENTRE


@dataclass(frozen=True)
class TrialResult:
    """One row of ``trial_results.csv`` plus the movement it summarises and the true goal."""

    trial_num: int
    block_num: int
    trial_in_block: int
    start_time: float
    end_time: float
    distance: float
    score: float
    track: TrialTrack
    goal: Point
    strategy_point: Point

    @property
    def duration(self) -> float:
        """DeFINE's ``time`` column."""
        return float_duration(self.start_time, self.end_time)

    @property
    def path_length(self) -> float:
        """DeFINE's ``pathlength``: float sum of the x-z steps between logged frames."""
        return path_length(self.track.x, self.track.z)


@dataclass(frozen=True)
class SessionRecord:
    """Everything a session folder holds."""

    spec: SessionSpec
    trials: tuple[TrialResult, ...]
    log: tuple[tuple[float, str, str], ...]
    sound_on: tuple[bool, ...]
    scoring_method: str | None


def _sound(n: int, rng: np.random.Generator) -> tuple[bool, ...]:
    """The operator's sound button per trial: mostly on; now and then switched once during the session."""
    on = bool(rng.random() < 0.8)
    switch = int(rng.integers(1, n)) if n > 1 and rng.random() < 0.15 else n
    return tuple(on if i < switch else not on for i in range(n))


def _opening_log(spec: SessionSpec, t: float, rng: np.random.Generator) -> list[tuple[float, str, str]]:
    """The log lines before the first trial (commas are stripped from messages when written)."""
    log: list[tuple[float, str, str]] = []
    if rng.random() < 0.85:  # keyboard sessions usually run without the headset connected
        log.append((0.0, "Warning", "VR Inputs not set! Are the VR devices connected?"))
    log += [
        (0.0, "Log", f"Loaded: {spec.operator.participant_list}"),
        (t, "Log", f"Updating: {spec.operator.participant_list}"),
    ]
    if "max_forward_speed" not in spec.settings.environment:
        message = 'Key "max_forward_speed" not found in settings file, using default value (2) instead.'
        log.append((t, "Warning", message))
    return log


def _goal_for(training: bool, previous: int, n_goals: int, rng: np.random.Generator) -> int:
    """Training: the participant mostly heads for last trial's goal (70 %); test: DeFINE's random pick."""
    if training:
        keep = rng.random() < 0.7
        return previous if keep else int(rng.integers(n_goals))
    return int(rng.integers(n_goals))


def _flies(
    spec: SessionSpec, trial: int, t: float, radius: float, goals: tuple[int, ...]
) -> tuple[FlyPath, ...]:
    """The flies of ``goals`` over the trial's time limit, each walk seeded from the trial as logged."""
    fly = FlySpec.from_environment(spec.settings.environment, radius)
    t0 = float(format_single(t))  # the start time as the movement file logs it (and ingest reads it)
    label = scenario_label(spec.experiment)
    duration = float(spec.settings.scenario["trial_time"]) + 1.0
    return tuple(
        fly_path(t0, duration, spec.settings.goals[g], fly, fly_seed(label, spec.session_num, trial, g, t0))
        for g in goals
    )


def _score(spec: SessionSpec, duration: float, distance: float) -> float:
    if spec.settings.score is None:
        return legacy_score(duration, distance, spec.settings.scenario)
    return release_score(duration, distance, spec.settings.score)


def simulate_session(spec: SessionSpec, traits: Traits, rng: np.random.Generator) -> SessionRecord:
    """Run every trial of ``spec`` for the participant ``traits``; deterministic for ``rng``."""
    env, st = spec.settings.environment, spec.settings
    clock = FrameClock.draw(rng)
    loco = Locomotion(max_forward_speed=float(env.get("max_forward_speed", 2)))
    trial_time = float(st.scenario["trial_time"])
    release = spec.build == "release"
    t = float(rng.uniform(150.0, 3000.0))
    log = _opening_log(spec, t, rng)
    trials: list[TrialResult] = []
    previous_goal = int(rng.integers(len(st.goals)))
    memory = Memory()
    half = float(env["room_size"][0]) / 2.0
    for i in range(spec.n_training + spec.n_testing):
        training = i < spec.n_training
        goal_index = previous_goal = _goal_for(training, previous_goal, len(st.goals), rng)
        radius = float(env["fly_training_radius" if training else "fly_test_radius"])
        shown = tuple(range(len(st.goals))) if training else (goal_index,)
        flies = _flies(spec, i + 1, t, radius, shown)
        ctx = TrialContext(
            start=st.starts[int(rng.integers(len(st.starts)))],
            goals=st.goals,
            goal_index=goal_index,
            trials_done=i,
            fly_radius=radius,
            fly_speed=float(env["fly_speed"]),
            start_time=t,
            walls=training or not env["remove_walls_for_test"],
            novelty=0.0 if training else 0.25 * math.exp(-(i - spec.n_training) / 3.0),
            half=half,
            fog=not training and bool(env.get("use_fog_in_test", False)),
        )
        track = run_trial(
            ctx,
            traits,
            rng,
            clock=clock,
            loco=loco,
            trial_time=trial_time,
            start_block=training,
            flies=flies,
            own=shown.index(goal_index),
            memory=memory,
            strategy=spec.strategy,
        )
        if track.centre is not None and track.observations:
            memory.remember(track.centre)  # where they believe the goal is (their strategy aside)
        own_fly = flies[shown.index(goal_index)]
        first_fly = None if track.first_seen is None else own_fly.position(track.first_seen)
        point = spec.strategy.intended(st.goals[goal_index], radius, track.decided_at, first_fly)
        active = None if training else goal_index
        deadzone = float((st.score or st.scenario).get("distance_deadzone", 0))
        distance = final_distance(track.end_x, track.end_z, st.goals, active, deadzone)
        trials.append(
            TrialResult(
                trial_num=i + 1,
                block_num=1 if training or not spec.n_training else 2,  # no practice block: one block
                trial_in_block=i + 1 if training else i + 1 - spec.n_training,
                start_time=t,
                end_time=track.end_time,
                distance=distance,
                score=_score(spec, float_duration(t, track.end_time), distance),
                track=track,
                goal=st.goals[goal_index],
                strategy_point=(float(point[0]), float(point[1])),
            )
        )
        log.append((track.end_time, "Log", "Ending trial"))
        t = track.end_time
        if release:
            t += float(rng.uniform(0.8, float(st.score["score_time"]))) if st.score else 0.0
            if i + 1 == spec.n_training and spec.n_testing:
                t += float(rng.uniform(25.0, 120.0))  # the block's questionnaire form
    return SessionRecord(
        spec=spec,
        trials=tuple(trials),
        log=tuple(log),
        sound_on=_sound(len(trials), rng),
        scoring_method=st.score["keyword"] if st.score else None,
    )
