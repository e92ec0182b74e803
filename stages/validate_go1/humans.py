"""Scenarios built from held-out human trials, so the robot's path can be compared with a person's.

From a dataset (``--humans DATASET``, read with the project's loader) the people of fold 0 of
``stages.common.io.splits.participant_folds`` (k = 5, or the number of people when fewer) are taken: the
exported policy's training holds them out (they only choose its number of epochs;
``stages/train/cv.py final_split``), so the policy never fitted their paths. Of their test-block trials
(the hidden goal, as in DeFINE's test blocks) with a resolved goal and a fly track, ``n`` are chosen,
dealt round-robin over the people in sorted order, each person's taken in a spread order (index ``i``
ranked by ``frac(0.618 i)``) so they span sessions.

Each becomes a scenario of group ``human``: the same room (DeFINE's floor, walls just outside it), the
person's start position (moved in to 0.4 m from the walls if closer) and heading, the goal with DeFINE's
0.5 m disc, and the light moving as the fly did: circling the goal at the track's mean radius, from its
starting angle, at its angular speed (sign included), with the spread of its radius as ``jitter_m``.
The person's path is kept beside the scenario for :mod:`stages.validate_go1.likeness`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from stages.common.io.dataset import Episode, EpisodeInfo, ReaderError, open_dataset
from stages.common.io.splits import participant_folds
from stages.validate_go1.errors import ScenarioError
from stages.validate_go1.scenarios import LightOrbit, Scenario
from stages.validate_go1.suite import HIDDEN_GOAL_RADIUS

__all__ = ["HumanTrial", "human_trials"]

FOLDS = 5
START_MARGIN = 0.4  # m from the walls


@dataclass(frozen=True)
class HumanTrial:
    """A scenario rebuilt from a person's trial, with the path they walked (room frame, m)."""

    scenario: Scenario
    episode_id: str
    path: tuple[tuple[float, float], ...]


def _orbit(ep: Episode, goal: tuple[float, float]) -> LightOrbit | None:
    xy = np.asarray(ep.stimulus_xy, dtype=np.float64)
    ok = np.all(np.isfinite(xy), axis=1)
    if ok.sum() < 10:
        return None
    t, rel = np.asarray(ep.t)[ok], xy[ok] - np.asarray(goal)
    radius = np.hypot(rel[:, 0], rel[:, 1])
    angle = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    speed = float(np.polyfit(t, angle, 1)[0]) if t[-1] > t[0] else 1.0
    return LightOrbit(
        radius_m=round(float(radius.mean()), 3),
        speed_rad_s=round(speed, 3),
        phase_rad=round(float(angle[0] - speed * t[0]), 4),
        jitter_m=round(min(0.3, float(radius.std())), 3),
    )


def _scenario(name: str, ep: Episode) -> Scenario | None:
    m = ep.meta
    goal = m.get("active_goal")
    if goal is None or not m.get("stimulus", {}).get("rows"):
        return None
    goal = (float(goal[0]), float(goal[1]))
    room = (float(m["room_size"][0]), float(m["room_size"][2]))
    orbit = _orbit(ep, goal)
    if orbit is None:
        return None
    hx, hy = room[0] / 2 - START_MARGIN, room[1] / 2 - START_MARGIN
    x0, y0 = float(np.clip(ep.xy[0, 0], -hx, hx)), float(np.clip(ep.xy[0, 1], -hy, hy))
    reach = orbit.radius_m + orbit.jitter_m
    if abs(goal[0]) + reach > room[0] / 2 or abs(goal[1]) + reach > room[1] / 2:
        return None  # the fly's circle leaves the floor: the robot's light could not follow it
    try:
        return Scenario(
            name=name,
            room_size=room,
            start=(round(x0, 3), round(y0, 3), round(float(ep.yaw[0]), 4)),
            goal=goal,
            orbit=orbit,
            goal_radius=HIDDEN_GOAL_RADIUS,
            group="human",
            novel=False,
        )
    except ScenarioError:
        return None


def human_trials(dataset: Path, n: int) -> list[HumanTrial]:
    """Up to ``n`` scenarios from held-out people's test trials in ``dataset`` (module doc)."""
    try:
        ds = open_dataset(dataset)
        people = ds.participants
        held_out = participant_folds(people, max(2, min(FOLDS, len(people))))[0]
        infos = sorted(ds.episodes(block="test", participant=held_out), key=lambda i: i.path)
    except (ReaderError, OSError, ValueError) as err:
        raise ScenarioError(f"{dataset}: cannot read human trials ({err}); pass a dataset folder") from err
    by_person: dict[str, list[EpisodeInfo]] = {}
    for info in infos:
        by_person.setdefault(info.participant, []).append(info)
    for person, trials in by_person.items():  # spread over each person's sessions and trials, not the first
        order = sorted(range(len(trials)), key=lambda i: (i * 0.618034) % 1.0)
        by_person[person] = [trials[i] for i in order]
    depth = max(map(len, by_person.values()), default=0)
    queue = [by_person[p][k] for k in range(depth) for p in sorted(by_person) if k < len(by_person[p])]
    out: list[HumanTrial] = []
    for info in queue:
        if len(out) >= n:
            break
        ep = ds.load(info)
        s = _scenario(f"human{len(out):02d}", ep)
        if s is not None:
            path = tuple(
                (round(float(x), 3), round(float(y), 3)) for x, y in ep.xy[:: max(1, len(ep.xy) // 300)]
            )
            out.append(HumanTrial(s, str(ep.meta["episode_id"]), path))
    return out
