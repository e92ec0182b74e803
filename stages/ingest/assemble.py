"""One trial -> :class:`~stages.common.io.episode_io.EpisodeData`: coordinates, goal, flies, scene, metadata.

Room frame (FORMAT.md): ``x = pos_x``, ``y = pos_z``; yaw ``psi = radians(90 - rot_y)``. Times are rebased
to the first kept row: ``t = round(T - T_0, 6)`` (``fields.time`` is that value in plain decimals). The
block comes from ``trial_results.csv`` when the session finished, else from the settings' trial counts
(training first). Every fly the trial showed is reconstructed (:func:`flies_shown`: every goal's in
training, the active goal's only in a test block with ``one_active_goal_in_test``), in goal order; the
fly of the resolved goal is also the ``/stimulus/pose`` track.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from stages.common.io.episode_io import FORMAT_VERSION, EpisodeData, FlyRows, episode_id
from stages.common.nav.stimulus import FlySpec
from stages.ingest.goals import GoalResolution, resolve_goal
from stages.ingest.layout import layout_id
from stages.ingest.movement import Movement
from stages.ingest.parse import RejectedFile
from stages.ingest.scene import build_scene
from stages.ingest.settings import SessionSettings
from stages.ingest.stimulus import FlyReconstruction, fly_spec, reconstruct_fly
from stages.ingest.truth import TrialTruth

__all__ = ["TrialContext", "assemble_episode", "block_of", "flies_shown"]

_SCORING = re.compile(r"Method [0-9]{1,2}|speed|accuracy|none")


@dataclass(frozen=True)
class TrialContext:
    """What one trial's episode needs besides its movement rows (no raw identifier in it)."""

    participant: str
    session: int
    trial: int
    scenario: str
    locomotion: str
    settings: SessionSettings
    result: dict[str, str] | None
    quasi_identifiers: dict[str, str | None]
    truth: TrialTruth | None
    goal_tolerance_m: float


def _float(record: dict[str, str] | None, key: str, minimum: float | None = None) -> float | None:
    if record is None or key not in record:
        return None
    try:
        value = float(record[key])
    except ValueError:
        return None
    if not math.isfinite(value) or (minimum is not None and value < minimum):
        return None
    return value


def _int(record: dict[str, str], key: str) -> int | None:
    value = record.get(key, "")
    return int(value) if value.isascii() and value.isdigit() and 0 < int(value) < 10_000 else None


def block_of(ctx: TrialContext) -> tuple[int | None, int | None, str]:
    """``(block, trial_in_block, block_name)`` of the trial; raise :class:`RejectedFile` if unknowable."""
    n_training = ctx.settings.n_training
    if ctx.result is not None:
        block, in_block = _int(ctx.result, "block_num"), _int(ctx.result, "trial_num_in_block")
        name = "training" if block == 1 and n_training != 0 else "test"
        if block is None:
            raise RejectedFile("trial_results.csv row has no valid block_num")
        return block, in_block, name
    if n_training < 0 or ctx.settings.n_testing < 0:
        raise RejectedFile("session aborted (no trial_results.csv) and the settings lack trial counts")
    if not 1 <= ctx.trial <= n_training + ctx.settings.n_testing:
        raise RejectedFile("session aborted and the trial number is outside the settings' trial counts")
    if ctx.trial <= n_training:
        return 1, ctx.trial, "training"
    return (2 if n_training > 0 else 1), ctx.trial - n_training, "test"


def _start_xy(settings: SessionSettings, first: np.ndarray) -> tuple[float, float]:
    """The settings' start nearest the first kept position (within 1 m), else that position."""
    x, y = float(first[0]), float(first[1])
    near = [(math.hypot(sx - x, sy - y), (sx, sy)) for sx, sy, _ in settings.starts]
    best = min(near, default=(math.inf, (x, y)))
    return best[1] if best[0] <= 1.0 else (x, y)


def _scoring_method(result: dict[str, str] | None) -> str | None:
    value = None if result is None else result.get("scoring_method")
    if not value:
        return None
    return value if _SCORING.fullmatch(value) else "other"


@dataclass(frozen=True)
class _Path:
    """The kept rows in the room frame: seconds since the first row, positions, headings."""

    t: np.ndarray
    xy: np.ndarray
    yaw: np.ndarray


@dataclass(frozen=True)
class _Fly:
    """The block's fly settings, the flies shown (goal index -> reconstructed track), how they were known,
    and the resolved goal's centre (whose fly is ``/stimulus/pose``)."""

    radius: float | None
    spec: FlySpec | None
    center: tuple[float, float] | None
    track: FlyReconstruction
    shown: str
    flies: dict[int, FlyReconstruction]


def _path(movement: Movement) -> _Path:
    t = np.round(movement.t_raw - movement.t_raw[0], 6)
    if np.any(np.diff(t) <= 0):
        raise RejectedFile("row times closer than a microsecond cannot be told apart")
    return _Path(t, np.column_stack((movement.x, movement.z)), np.radians(90.0 - movement.rot_y))


def flies_shown(
    settings: SessionSettings, block_name: str, resolution: GoalResolution
) -> tuple[tuple[int, ...], str]:
    """The goal indices whose flies the trial showed, in goal order, and how that is known: ``all_goals``
    (DeFINE shows a fly at every goal), ``active_goal`` (a test block with ``one_active_goal_in_test``: the
    resolved active goal's only; with one goal that is the goal), ``unknown`` (that goal unresolved)."""
    if block_name == "test" and settings.one_active_goal_in_test:
        if resolution.index is None:
            return (), "unknown"
        return (resolution.index,), "active_goal"
    return tuple(range(len(settings.goals))), "all_goals"


def _fly(movement: Movement, ctx: TrialContext, block_name: str, resolution: GoalResolution) -> _Fly:
    settings = ctx.settings
    center = resolution.goal(settings.goals)
    radius = settings.fly_training_radius if block_name == "training" else settings.fly_test_radius
    spec = fly_spec(settings, radius)
    goals, how = flies_shown(settings, block_name, resolution)
    flies = {
        g: reconstruct_fly(movement.t_raw, settings.goals[g], spec, (ctx.scenario, ctx.session, ctx.trial, g))
        for g in goals
    }
    track = flies.get(resolution.index) if resolution.index is not None else None
    if track is None:  # the resolved goal's fly was not shown, or no goal resolved
        track = reconstruct_fly(movement.t_raw, None, spec, (ctx.scenario, ctx.session, ctx.trial, None))
    return _Fly(radius, spec, center, track, how, flies)


def _rows(track: FlyReconstruction) -> int:
    return int(np.all(np.isfinite(track.xy), axis=1).sum())


def _stimulus_meta(settings: SessionSettings, fly: _Fly) -> dict[str, Any]:
    spec = fly.spec
    return {
        "reconstructed": True,
        "radius": fly.radius,
        "speed": settings.fly_speed,
        "height": settings.fly_height,
        "center": None if fly.center is None else list(fly.center),
        "rows": _rows(fly.track),
        "offset": None if spec is None else spec.offset,
        "offset_step": None if spec is None else spec.step,
        "height_range": None if spec is None else [spec.min_height, spec.max_height],
        "flies_shown": fly.shown,
        "flies": [
            {"goal_index": g, "center": list(settings.goals[g]), "rows": _rows(track)}
            for g, track in fly.flies.items()
        ],
    }


def _trial_meta(ctx: TrialContext) -> dict[str, Any]:
    """Who, which trial, and what ``trial_results.csv`` says of it."""
    block, in_block, block_name = block_of(ctx)
    return {
        "format_version": FORMAT_VERSION,
        "episode_id": episode_id(ctx.participant, ctx.session, ctx.trial),
        "participant": ctx.participant,
        "session": ctx.session,
        "trial": ctx.trial,
        "trial_in_block": in_block,
        "block": block,
        "block_name": block_name,
        "session_complete": ctx.result is not None,
        "scenario": ctx.scenario,
        "locomotion": ctx.locomotion,
        "scoring_method": _scoring_method(ctx.result),
        "score": _float(ctx.result, "score"),
        "distance": _float(ctx.result, "distance", 0.0),
        "path_length": _float(ctx.result, "path_length", 0.0),
    }


def _room_meta(settings: SessionSettings, walls: bool, path: _Path) -> dict[str, Any]:
    """The path's own figures and the room it was walked in."""
    steps = np.hypot(np.diff(path.xy[:, 0]), np.diff(path.xy[:, 1]))
    return {
        "path_length_computed": round(float(steps.sum()), 6),
        "duration_s": float(path.t[-1]),
        "trial_time_limit_s": settings.trial_time_s if (settings.trial_time_s or -1) >= 0 else None,
        "room_size": list(settings.room_size),
        "layout": layout_id(settings),
        "walls_present": walls,
        "goals": [list(g) for g in settings.goals],
        "start": [float(path.xy[0, 0]), float(path.xy[0, 1]), round(float(path.yaw[0]), 9)],
    }


def _goal_meta(
    ctx: TrialContext, resolution: GoalResolution, center: tuple[float, float] | None
) -> dict[str, Any]:
    truth = ctx.truth
    point = None if truth is None else truth.strategy_point
    return {
        "active_goal": None if center is None else list(center),
        "active_goal_index": resolution.index,
        "goal_resolution": resolution.method,
        "goal_resolution_error_m": resolution.error_m,
        "true_goal": None if truth is None else list(truth.goal),
        "true_strategy": None if truth is None else truth.strategy,
        "true_strategy_point": None if truth is None or point is None else list(point),
    }


def _rows_meta(movement: Movement, kept: int) -> dict[str, Any]:
    return {
        "rows": {
            "source": movement.source_rows,
            "kept": kept,
            "dropped": movement.dropped,
            "repaired": movement.repaired_counts,
        },
        "source_format": movement.source_format,
        "source_columns": list(movement.columns),
    }


def _raw_texts(t: np.ndarray, movement: Movement) -> tuple[tuple[str, ...], ...]:
    """Each kept row's fields as text, ``time`` rebased (plain decimals)."""
    times = [f"{v:.6f}".rstrip("0").rstrip(".") for v in t.tolist()]
    return tuple((time, *texts[1:]) for time, texts in zip(times, movement.texts, strict=True))


def assemble_episode(movement: Movement, ctx: TrialContext) -> EpisodeData:
    """The episode of one trial (see the module docstring): the trial's facts, its path in the room frame,
    the goal it resolves to, the fly of its block, the scene, and the metadata that records them."""
    trial = _trial_meta(ctx)
    settings = ctx.settings
    path = _path(movement)
    last = (float(path.xy[-1, 0]), float(path.xy[-1, 1]))
    resolution = resolve_goal(settings.goals, last, trial["distance"], ctx.goal_tolerance_m)
    fly = _fly(movement, ctx, trial["block_name"], resolution)
    walls = not (trial["block_name"] == "test" and settings.remove_walls_for_test)
    meta: dict[str, Any] = {
        **trial,
        **_room_meta(settings, walls, path),
        **_goal_meta(ctx, resolution, fly.center),
        "stimulus": _stimulus_meta(settings, fly),
        **_rows_meta(movement, len(path.t)),
        "quasi_identifiers": dict(ctx.quasi_identifiers),
    }
    start = _start_xy(settings, path.xy[0])
    return EpisodeData(
        meta=meta,
        t=path.t,
        xy=path.xy,
        yaw=path.yaw,
        stimulus_xy=fly.track.xy,
        stimulus_z=fly.track.height,
        raw_columns=movement.columns,
        raw_texts=_raw_texts(path.t, movement),
        row_index=movement.row_index,
        repaired=movement.repaired,
        scene=build_scene(settings.room_size, walls, settings.goals, resolution.index, start),
        flies=tuple(FlyRows(g, track.xy, track.height) for g, track in fly.flies.items()),
    )
