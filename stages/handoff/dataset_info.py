"""``info.json`` and ``stats.json`` of a bundle, in the spirit of LeRobot's dataset ``meta/``.

``info.json`` says what every feature of a frame is (dtype, shape, unit, frame of reference, description,
where it comes from), how much data there is (episodes, frames, participants, sessions, per block, tier and
split) and how it was sampled (the frame interval: DeFINE logs once per rendered frame, so the rate
varies). ``stats.json`` holds per-feature statistics over every frame of the dataset (count, mean, std,
min, max and quantiles), plus those of the training steps' state and action features. Both come from the
bundle's own episodes read with the bundle's own reader (:mod:`miracle_reader`), so they describe exactly
what a receiving lab loads; numbers are rounded to 9 significant digits so reruns give the same bytes.
"""

from __future__ import annotations

import itertools
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from stages.common.io.dataset import ACTION_NAMES, STATE_NAMES, MiracleDataset, step_features

__all__ = ["FEATURES", "QUANTILES", "dataset_info", "dataset_stats"]

QUANTILES = (0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99)
_ROOM = "room (right-handed, z up, origin at the room centre)"
#: name -> (dtype, unit, frame, description) of every column of ``MiracleDataset.frame``
FEATURES: dict[str, tuple[str, str, str, str]] = {
    "t": ("float64", "s", "episode time", "time since the episode's first kept row"),
    "x": ("float64", "m", _ROOM, "participant position x (DeFINE pos_x)"),
    "y": ("float64", "m", _ROOM, "participant position y (DeFINE pos_z)"),
    "yaw": ("float64", "rad", _ROOM, "heading, counter-clockwise from +x, radians(90 - rot_y), in (-pi, pi]"),
    "stimulus_x": (
        "float64",
        "m",
        _ROOM,
        "reconstructed stimulus (the fly) x; NaN where not reconstructable",
    ),
    "stimulus_y": (
        "float64",
        "m",
        _ROOM,
        "reconstructed stimulus (the fly) y; NaN where not reconstructable",
    ),
    "stimulus_reconstructed": (
        "bool",
        "",
        "",
        "whether the row has a stimulus position; it is always reconstructed from the settings, never logged",
    ),
    "row_index": ("int64", "", "", "0-based data line of the source player_movement file"),
    "repaired": (
        "string",
        "",
        "",
        "comma-separated repair reasons of the row (docs/FORMAT.md), '' when none",
    ),
}
_RAW = "original text of DeFINE's column {name!r}" + " ({what})"
_RAW_WHAT = {
    "time": "seconds, rebased to the episode start",
    "pos_x": "metres",
    "pos_z": "metres",
    "rot_y": "degrees, clockwise seen from above, 0 = +z",
    "Sound On": "True/False",
    "Lights On": "True/False",
}


def _round(value: float) -> float | None:
    return None if not np.isfinite(value) else float(f"{value:.9g}")


def _describe(values: np.ndarray) -> dict[str, Any]:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return {"count": 0}
    qs = np.quantile(finite, QUANTILES)
    return {
        "count": int(finite.size),
        "mean": _round(float(finite.mean())),
        "std": _round(float(finite.std())),
        "min": _round(float(finite.min())),
        "max": _round(float(finite.max())),
        "quantiles": {f"q{round(q * 100):02d}": _round(float(v)) for q, v in zip(QUANTILES, qs, strict=True)},
    }


def _feature_entries(raw_columns: Iterable[str]) -> dict[str, dict[str, Any]]:
    out = {
        name: {"dtype": dtype, "shape": [1], "unit": unit, "frame": frame, "description": text}
        for name, (dtype, unit, frame, text) in FEATURES.items()
    }
    for name in raw_columns:
        what = _RAW_WHAT.get(name, "as logged")
        out[f"raw_{name}"] = {
            "dtype": "string",
            "shape": [1],
            "unit": "",
            "frame": "DeFINE (Unity: left-handed, y up)" if name in ("pos_x", "pos_z", "rot_y") else "",
            "description": _RAW.format(name=name, what=what),
        }
    return out


def _by_split(infos: list[Any], split_of: dict[str, str]) -> dict[str, int]:
    return dict(sorted(Counter(split_of[i.participant] for i in infos).items()))


def _intervals(frames: pd.DataFrame) -> np.ndarray:
    t = frames["t"].to_numpy(dtype=np.float64)
    ids = frames["episode_id"].to_numpy()
    same = np.asarray(ids[1:] == ids[:-1], dtype=bool)
    return np.asarray(np.diff(t)[same], dtype=np.float64)


def dataset_info(ds: MiracleDataset, frames: pd.DataFrame, version: str) -> dict[str, Any]:
    """The ``info.json`` record of ``ds`` (every frame already loaded as ``frames``)."""
    infos = ds.episodes()
    raw_columns = [c.removeprefix("raw_") for c in frames.columns if c.startswith("raw_")]
    dt = _intervals(frames)
    split_of: dict[str, str] = {}
    if ds.splits is not None:
        split_of = {
            p: name for name in ("train", "validation", "test") for p in ds.splits["recommended"][name]
        }
    return {
        "format": "miracle.bundle_info/1",
        "dataset_version": version,
        "episode_format_version": int(ds.manifest["format_version"]),
        "counts": {
            "episodes": len(infos),
            "frames": len(frames),
            "participants": len(ds.participants),
            "sessions": len({(i.participant, i.session) for i in infos}),
            "episodes_by_block": dict(sorted(Counter(i.block_name for i in infos).items())),
            "episodes_by_tier": dict(
                sorted(Counter(str(i.tier) for i in infos if i.tier is not None).items())
            ),
            **({"episodes_by_split": _by_split(infos, split_of)} if split_of else {}),
        },
        "sampling": {
            "description": "DeFINE logs one row per rendered frame: the interval varies; resample if you "
            "need a fixed rate (training uses 0.1 s steps)",
            "interval_s": _describe(dt),
            "rate_hz_at_median_interval": _round(1.0 / float(np.median(dt))) if dt.size else None,
        },
        "features": _feature_entries(raw_columns),
        "steps": {
            "description": "state and action of MiracleDataset.torch_steps / step_features, from consecutive "
            "kept rows (reader/README.md)",
            "state": list(STATE_NAMES),
            "action": list(ACTION_NAMES),
            "action_units": {"speed": "m/s", "turn_rate": "rad/s"},
        },
        "files": {
            "episodes": "episodes/<participant>_S<sss>_T<ttt>.mcap",
            **({"splits": "splits.json"} if ds.splits is not None else {}),
            "stats": "stats.json",
            "reader": "reader/ (source) and reader/dist/*.whl (pip install it)",
        },
    }


@dataclass(frozen=True)
class _Track:
    t: np.ndarray
    xy: np.ndarray
    yaw: np.ndarray
    stimulus_xy: np.ndarray


def _tracks(frames: pd.DataFrame) -> list[_Track]:
    """Each episode's arrays out of the stacked frames (episodes are contiguous in ``frames``)."""
    ids = frames["episode_id"].to_numpy()
    starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]]) if len(ids) else np.zeros(0, int)
    t, x, y = (frames[c].to_numpy(dtype=np.float64) for c in ("t", "x", "y"))
    yaw, sx, sy = (frames[c].to_numpy(dtype=np.float64) for c in ("yaw", "stimulus_x", "stimulus_y"))
    bounds = [*starts.tolist(), len(ids)]
    return [
        _Track(t[a:b], np.column_stack([x[a:b], y[a:b]]), yaw[a:b], np.column_stack([sx[a:b], sy[a:b]]))
        for a, b in itertools.pairwise(bounds)
    ]


def dataset_stats(frames: pd.DataFrame) -> dict[str, Any]:
    """The ``stats.json`` record: statistics of every numeric feature over every frame, and of the steps."""
    numeric = [c for c, (dtype, *_rest) in FEATURES.items() if dtype in ("float64", "int64")]
    features = {c: _describe(frames[c].to_numpy(dtype=np.float64)) for c in numeric}
    share = float(frames["stimulus_reconstructed"].mean()) if len(frames) else 0.0
    features["stimulus_reconstructed"] = {"count": len(frames), "share_true": _round(share)}
    states, actions = [], []
    for track in _tracks(frames):
        s, a = step_features(track)
        states.append(s)
        actions.append(a)
    state = np.concatenate(states) if states else np.zeros((0, len(STATE_NAMES)))
    action = np.concatenate(actions) if actions else np.zeros((0, len(ACTION_NAMES)))
    return {
        "format": "miracle.bundle_stats/1",
        "quantiles": list(QUANTILES),
        "frames": len(frames),
        "features": features,
        "state": {n: _describe(state[:, k].astype(np.float64)) for k, n in enumerate(STATE_NAMES)},
        "action": {n: _describe(action[:, k].astype(np.float64)) for k, n in enumerate(ACTION_NAMES)},
    }
