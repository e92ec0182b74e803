"""Scenarios built from held-out human trials, so the robot's path can be compared with a person's.

From a dataset (``--humans DATASET``, read with the project's loader) the people the exported policy never
trained on are taken. When the policy's training record names this dataset (its ``manifest.json`` hash),
they are the people it lists as ``held_out_participants`` (the final model's epoch choosers, whom it never
trained on: ``stages/train/cv.py final_split``); an older artifact without that list is taken to hold out
fold 0 of ``stages.common.io.splits.participant_folds`` with k = 5 (training's default; a policy trained
with another ``--folds`` held out another fold 0). When it names another dataset, every person of this one
is new to the policy. Of their test-block trials (the hidden goal, as in DeFINE's test blocks) with a
resolved goal and a fly track, ``n`` are chosen, dealt round-robin over the people, each person's taken in
a spread order (index ``i`` ranked by ``frac(0.618 i)``) so they span sessions and layouts. People are
ordered by what they did (:func:`person_order`: their trials' sessions, numbers, rows and durations), not
by their pseudonyms, so another key picks the same trials, peers and person numbers.

Each becomes a scenario of group ``human``: the same room (the trial's floor, walls just outside it), the
person's start position (moved in to 0.4 m from the walls if closer) and heading, the goal with DeFINE's
0.5 m disc, and the light moving as the fly did: circling the goal at the track's mean radius, from its
starting angle, at its angular speed (sign included), with the spread of its radius as ``jitter_m``.
Where the fly's circle left the floor (DeFINE's fly flew through walls: a 1.5 m circle round a goal 1 m
from a wall), its radius is pulled in to stay ``WALL_CLEARANCE`` inside the walls; the centre, the goal,
is unchanged. A trial whose circle would shrink below ``MIN_RADIUS`` is skipped.
The person's path is kept beside the scenario for :mod:`stages.validate_go1.likeness`.

The spread between people, the ceiling of human-likeness: for each chosen trial, the first (in person
order, then session and trial) test trial of *another* person, held out or not, with the same layout
(``meta["layout"]``), start and goal (the settings' values), is its ``peer``; the distance between the two
people's paths is what a controller could at best hope for. Trials without such a peer have none (a study
where every person has a layout of their own has no peers at all).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from stages.common.io.dataset import Episode, EpisodeInfo, MiracleDataset, ReaderError, open_dataset
from stages.common.io.hashing import sha256_file
from stages.common.io.splits import participant_folds
from stages.validate_go1.errors import ScenarioError
from stages.validate_go1.likeness import path_distances
from stages.validate_go1.scenarios import LightOrbit, Scenario
from stages.validate_go1.suite import HIDDEN_GOAL_RADIUS

__all__ = ["HumanTrial", "held_out_people", "human_trials", "person_order"]

FOLDS = 5
START_MARGIN = 0.4  # m from the walls
PATH_POINTS = 300  # at most, of a person's path
WALL_CLEARANCE = 0.05  # m: a light circle is pulled in to stay this far inside the walls
MIN_RADIUS = 0.3  # m: below this (a goal at a wall) the trial is skipped

Path2 = tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class HumanTrial:
    """A scenario rebuilt from a person's trial, with the path they walked (room frame, m), who walked it
    (``person``: their index among the held-out people in :func:`person_order`), its layout id, the
    path of another person on the same layout, start and goal (``peer``, or None), and which people were
    held out (``held_out``)."""

    scenario: Scenario
    episode_id: str
    path: Path2
    person: int = 0
    layout: str = ""
    peer: Path2 | None = None
    held_out: str = ""  # which people count as held out, and why

    def record(self) -> dict[str, Any]:
        """What the report keeps of the trial: the person, the layout, the people's own spread, and which
        people were held out."""
        people = None if self.peer is None else path_distances(np.asarray(self.peer), np.asarray(self.path))
        return {"person": self.person, "layout": self.layout, "people": people, "held_out": self.held_out}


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
    room_left = min(room[0] / 2 - abs(goal[0]), room[1] / 2 - abs(goal[1])) - WALL_CLEARANCE
    if orbit.radius_m + orbit.jitter_m > room_left:  # the fly's circle leaves the floor: pull it in
        orbit = replace(orbit, radius_m=round(room_left - orbit.jitter_m, 3))
        if orbit.radius_m < MIN_RADIUS:
            return None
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


def _path(ep: Episode) -> Path2:
    step = max(1, -(-len(ep.xy) // PATH_POINTS))
    return tuple((round(float(x), 3), round(float(y), 3)) for x, y in ep.xy[::step])


def _trial_key(meta: dict[str, Any]) -> tuple[str, str, str] | None:
    """Layout, start and goal of a trial (the settings' values), or None when any is missing."""
    layout, start, goal = meta.get("layout"), meta.get("start"), meta.get("active_goal")
    if layout is None or start is None or goal is None:
        return None
    return str(layout), repr([float(v) for v in start]), repr([float(v) for v in goal])


def person_order(infos: Iterable[EpisodeInfo]) -> dict[str, int]:
    """Each person's rank by what they did: the sorted ``(session, trial, rows, duration)`` of their trials,
    never their pseudonym (which breaks a tie only between people whose every trial matches in all four)."""
    mine: dict[str, list[tuple[int, int, int, float]]] = {}
    for i in infos:
        mine.setdefault(i.participant, []).append((i.session, i.trial, i.rows, round(i.duration_s, 6)))
    order = sorted(mine, key=lambda p: (sorted(mine[p]), p))
    return {p: k for k, p in enumerate(order)}


def _spread(infos: Iterable[EpisodeInfo], rank: dict[str, int]) -> list[EpisodeInfo]:
    """Each person's trials in a spread order, dealt round-robin over the people in ``rank`` order."""
    by_person: dict[str, list[EpisodeInfo]] = {}
    for info in infos:
        by_person.setdefault(info.participant, []).append(info)
    for person, trials in by_person.items():  # spread over each person's sessions and trials, not the first
        order = sorted(range(len(trials)), key=lambda i: (i * 0.618034) % 1.0)
        by_person[person] = [trials[i] for i in order]
    depth = max(map(len, by_person.values()), default=0)
    people = sorted(by_person, key=rank.__getitem__)
    return [by_person[p][k] for k in range(depth) for p in people if k < len(by_person[p])]


def _peers(ds: MiracleDataset, tests: list[EpisodeInfo]) -> dict[tuple[str, str, str], list[EpisodeInfo]]:
    """Every test trial by its layout, start and goal (metadata only: fast)."""
    out: dict[tuple[str, str, str], list[EpisodeInfo]] = {}
    for info in tests:
        key = _trial_key(ds.meta(info))
        if key is not None:
            out.setdefault(key, []).append(info)
    return out


def held_out_people(
    dataset: Path, people: list[str], training: dict[str, Any] | None
) -> tuple[list[str], str]:
    """The people of ``dataset`` the policy never trained on, and why (module doc). ``training`` is the
    policy artifact's ``training`` record (it holds its dataset's manifest hash)."""
    trained_on = (training or {}).get("dataset_manifest_sha256")
    if trained_on and trained_on != sha256_file(dataset / "manifest.json"):
        return sorted(people), "all: the policy was trained on another dataset"
    named = (training or {}).get("held_out_participants")
    if isinstance(named, list):  # the artifact says whom it never trained on
        held = sorted(set(people) & {str(p) for p in named})
        return held, f"the {len(held)} people the policy never trained on (its training record)"
    k = max(2, min(FOLDS, len(people)))
    return participant_folds(people, k)[0], f"fold 0 of {k} participant folds: the policy's epoch choosers"


def human_trials(dataset: Path, n: int, training: dict[str, Any] | None = None) -> list[HumanTrial]:
    """Up to ``n`` scenarios from held-out people's test trials in ``dataset`` (module doc); ``training``:
    the policy artifact's training record (:func:`held_out_people`)."""
    try:
        ds = open_dataset(dataset)
        held_out, why = held_out_people(dataset, ds.participants, training)
        rank = person_order(ds.episodes())
        held_out = sorted(held_out, key=rank.__getitem__)
        tests = sorted(ds.episodes(block="test"), key=lambda i: (rank[i.participant], i.session, i.trial))
        peers = _peers(ds, tests)
        out: list[HumanTrial] = []
        for info in _spread((i for i in tests if i.participant in held_out), rank):
            if len(out) >= n:
                break
            ep = ds.load(info)
            s = _scenario(f"human{len(out):02d}", ep)
            if s is None:
                continue
            key = _trial_key(ep.meta)
            other = (
                next((p for p in peers.get(key, []) if p.participant != info.participant), None)
                if key
                else None
            )
            out.append(
                HumanTrial(
                    s,
                    str(ep.meta["episode_id"]),
                    _path(ep),
                    person=held_out.index(info.participant),
                    layout=str(ep.meta.get("layout", "")),
                    peer=None if other is None else _path(ds.load(other)),
                    held_out=why,
                )
            )
    except (ReaderError, OSError, ValueError) as err:
        raise ScenarioError(f"{dataset}: cannot read human trials ({err}); pass a dataset folder") from err
    return out
