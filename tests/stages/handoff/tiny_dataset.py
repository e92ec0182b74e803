"""A tiny, hand-made MIRACLE dataset (docs/FORMAT.md) for the handoff and loader tests.

Written with the project's own episode writer, so it is exactly what ingest would write for these rows:
``PARTICIPANTS`` x (one training + one test trial), ``ROWS`` rows each, a straight walk with a turn. By
default no fly is shown (``flies_shown`` unknown); with ``flies=True`` every episode shows its flies as
ingest writes them (episode format 3): the training trial every goal's, the test trial the active goal's.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from stages.common.io.episode_io import (
    FORMAT_VERSION,
    EpisodeData,
    FlyRows,
    episode_id,
    write_episode,
    write_manifest,
)

PARTICIPANTS = ("p-0123456789ab", "p-fedcba987654")
_PRIMITIVES = ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models")
ROWS = 25
DT = 0.05


def _scene(walls: bool, goals: list[list[float]], active: int) -> dict[str, Any]:
    zero = {"sec": 0, "nsec": 0}
    identity = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}

    def pose(x: float, y: float, z: float = 0.0) -> dict[str, Any]:
        return {"position": {"x": x, "y": y, "z": z}, "orientation": identity}

    def entity(name: str, **prims: Any) -> dict[str, Any]:
        return {
            "timestamp": zero,
            "frame_id": "room",
            "id": name,
            "lifetime": zero,
            "frame_locked": True,
            "metadata": [],
            **{k: [] for k in _PRIMITIVES},
            **prims,
        }

    grey, gold, blue = (
        {"r": 0.6, "g": 0.6, "b": 0.6, "a": 0.5},
        {"r": 1.0, "g": 0.8, "b": 0.0, "a": 1.0},
        {"r": 0.2, "g": 0.4, "b": 1.0, "a": 0.6},
    )
    entities = []
    if walls:
        cubes = [
            {"pose": pose(x, y, 1.0), "size": {"x": sx, "y": sy, "z": 2.0}, "color": grey}
            for x, y, sx, sy in ((5, 0, 0.1, 10), (-5, 0, 0.1, 10), (0, 5, 10, 0.1), (0, -5, 10, 0.1))
        ]
        entities.append(entity("walls", cubes=cubes))
    cylinders = [
        {
            "pose": pose(g[0], g[1], 0.05),
            "size": {"x": 0.5, "y": 0.5, "z": 0.1},
            "bottom_scale": 1.0,
            "top_scale": 1.0,
            "color": gold if i == active else blue,
        }
        for i, g in enumerate(goals)
    ]
    entities.append(entity("goals", cylinders=cylinders))
    arrow = {
        "pose": pose(0.0, -4.0, 0.1),
        "shaft_length": 0.4,
        "shaft_diameter": 0.05,
        "head_length": 0.15,
        "head_diameter": 0.12,
        "color": gold,
    }
    entities.append(entity("start", arrows=[arrow]))
    return {"deletions": [], "entities": entities}


GOALS = ([2.0, 3.0], [-2.0, 3.0])


def _shown(block: int, flies: bool) -> tuple[int, ...]:
    """The goals whose flies an episode of ``block`` shows: none, or every goal's (training), the active's."""
    return () if not flies else (0, 1) if block == 1 else (0,)


def episode_meta(
    participant: str, trial: int, block: int, n: int, path_length: float, *, flies: bool = False
) -> dict[str, Any]:
    """A complete ``episode`` record valid against ``miracle.episode``."""
    goals = [list(g) for g in GOALS]
    shown = _shown(block, flies)
    how = "unknown" if not shown else "all_goals" if block == 1 else "active_goal"
    return {
        "format_version": FORMAT_VERSION,
        "episode_id": episode_id(participant, 1, trial),
        "participant": participant,
        "session": 1,
        "trial": trial,
        "trial_in_block": 1,
        "block": block,
        "block_name": "training" if block == 1 else "test",
        "session_complete": True,
        "scenario": "scenario1",
        "locomotion": "keyboard",
        "scoring_method": "Method 1",
        "score": 80.0,
        "distance": 0.5,
        "path_length": round(path_length, 3),
        "path_length_computed": round(path_length, 3),
        "duration_s": round((n - 1) * DT, 6),
        "trial_time_limit_s": 60.0,
        "room_size": [10.0, 3.0, 10.0],
        "walls_present": block == 1,
        "goals": goals,
        "start": [0.0, -4.0, math.pi / 2],
        "active_goal": goals[0],
        "active_goal_index": 0,
        "goal_resolution": "distance_match" if block == 2 else "single_goal",
        "goal_resolution_error_m": 0.01,
        "true_goal": goals[0],
        "true_strategy": None,
        "true_strategy_point": None,
        "layout": "L0123456789ab",
        "stimulus": {
            "reconstructed": True,
            "radius": 1.0,
            "speed": 0.5,
            "height": 1.5,
            "center": goals[0],
            "rows": n,
            "offset": 0.0,
            "offset_step": 0.0,
            "height_range": [1.5, 1.5],
            "flies_shown": how,
            "flies": [{"goal_index": g, "center": goals[g], "rows": n} for g in shown],
        },
        "rows": {"source": n + 1, "kept": n, "dropped": {"non_finite": 1}, "repaired": {}},
        "source_format": "define-6col",
        "source_columns": ["time", "pos_x", "pos_z", "rot_y", "Sound On", "Lights On"],
        "quasi_identifiers": {"age_band": "20-29", "gender": "undisclosed", "degree": "bachelor"},
    }


def _episode(participant: str, trial: int, block: int, bend: float, *, flies: bool = False) -> EpisodeData:
    n = ROWS
    t = np.arange(n) * DT
    s = np.linspace(0.0, 1.0, n)
    xy = np.stack([2.0 * s**2 * bend, -4.0 + 7.0 * s], axis=1)
    yaw = np.arctan2(np.gradient(xy[:, 1]), np.gradient(xy[:, 0]))
    circling = [np.stack([g[0] + np.cos(t), g[1] + np.sin(t)], axis=1) for g in GOALS]
    stim = circling[0]
    length = float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1)))
    raw = tuple(
        {
            "time": f"{t[i]:.3f}",
            "pos_x": f"{xy[i, 0]:.4f}",
            "pos_z": f"{xy[i, 1]:.4f}",
            "rot_y": f"{90.0 - math.degrees(yaw[i]):.2f}",
            "Sound On": "True",
            "Lights On": "False",
        }
        for i in range(n)
    )
    return EpisodeData(
        meta=episode_meta(participant, trial, block, n, length, flies=flies),
        t=t,
        xy=xy,
        yaw=yaw,
        stimulus_xy=stim,
        stimulus_z=1.5,
        raw_columns=tuple(raw[0]),
        raw_texts=tuple(tuple(row.values()) for row in raw),
        row_index=np.arange(n) + 1,
        repaired=tuple(() for _ in range(n)),
        scene=_scene(block == 1, [list(g) for g in GOALS], 0),
        flies=tuple(FlyRows(g, circling[g], 1.5) for g in _shown(block, flies)),
    )


def make_dataset(folder: Path, tiers: dict[str, int] | None = None, *, flies: bool = False) -> Path:
    """Write the tiny dataset to ``folder``; ``tiers`` maps ``block_name`` -> tier (default: no tiers);
    ``flies``: every episode shows its flies (module doc)."""
    folder = Path(folder)
    entries = []
    for p_index, participant in enumerate(PARTICIPANTS):
        for trial, block in ((1, 1), (2, 2)):
            data = _episode(participant, trial, block, bend=0.5 + p_index, flies=flies)
            rel = f"episodes/{data.meta['episode_id']}.mcap"
            digest = write_episode(folder / rel, data)
            n = len(data.t)
            entries.append(
                {
                    "path": rel,
                    "sha256": digest,
                    "participant": participant,
                    "session": 1,
                    "trial": trial,
                    "block": block,
                    "block_name": data.meta["block_name"],
                    "tier": None if tiers is None else tiers[data.meta["block_name"]],
                    "rows": n,
                    "source_rows": n + 1,
                    "messages": 3 + (3 + len(data.flies)) * n,
                    "duration_s": data.meta["duration_s"],
                }
            )
    manifest = {
        "format_version": FORMAT_VERSION,
        "tool_version": "0.1.0",
        "anonymisation": {
            "method": "HMAC-SHA256",
            "pseudonym_hex_chars": 12,
            "age_band_years": 10,
            "age_band_years_used": 10,
            "k": 2,
            "quasi_identifiers": ["age_band", "gender", "degree"],
            "suppressed_participants": 0,
            "steps": ["age generalised to 10-year bands"],
            "free_text": "dropped",
        },
        "ground_truth": True,
        "counts": {
            "sessions": 2,
            "participants": 2,
            "movement_files": 5,
            "episodes": 4,
            "rejected": 1,
            "source_rows": 4 * (ROWS + 1),
            "kept_rows": 4 * ROWS,
        },
        "episodes": entries,
        "rejected": [{"source": "p-fedcba987654 S001 T003", "reason": "empty movement file"}],
        "reports": [],
    }
    if tiers is not None:
        manifest["tiers"] = {"method": "trial index", "tiers": sorted(set(tiers.values()))}
    write_manifest(folder, manifest)
    return folder
