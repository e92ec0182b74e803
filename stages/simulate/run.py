"""``run(config)``: simulate the study, write it in DeFINE's format and the ground truth beside it.

The output folder is refused when it holds anything a previous simulation did not write (unless
``force``); a previous simulation's experiment folders are removed first, so a rerun with the same config
gives byte-identical files. The marker ``.miracle-simulate.json`` lists what was written (no ground truth).
"""

from __future__ import annotations

import itertools
import json
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from stages.common.io.atomic import atomic_write_json, remove_stale_temporaries
from stages.common.io.lock import LOCK_NAME, output_lock
from stages.simulate.config import SimulateConfig
from stages.simulate.define_writer import write_session
from stages.simulate.errors import OutputNotEmptyError
from stages.simulate.session import simulate_session
from stages.simulate.study import design_study

__all__ = ["MARKER", "TRUTH_FORMAT", "SimulateResult", "ThirdSummary", "run"]

MARKER = ".miracle-simulate.json"
TRUTH_FORMAT = "miracle.ground_truth/2"
_IGNORED = {LOCK_NAME, MARKER, ".simulated"}


@dataclass(frozen=True)
class ThirdSummary:
    """Means over the trials in one third of the trial indices (1-10, 11-20, 21-30 by default)."""

    first_trial: int
    last_trial: int
    trials: int
    path_length_m: float
    distance_m: float
    score: float
    duration_s: float


@dataclass(frozen=True)
class SimulateResult:
    """What was written, and how trial quality changes over the thirds of the trials."""

    out: Path
    truth_out: Path
    sessions: int
    trials: int
    rows: int
    experiments: tuple[str, ...]
    thirds: tuple[ThirdSummary, ...]


def _thirds(
    per_trial: list[tuple[int, float, float, float, float]], n_trials: int
) -> tuple[ThirdSummary, ...]:
    """``per_trial`` rows ``(trial_num, path_length, distance, score, duration)``; thirds by trial number."""
    edges = [round(n_trials * k / 3) for k in range(4)]
    out = []
    for lo, hi in itertools.pairwise(edges):
        rows = np.array([r[1:] for r in per_trial if lo < r[0] <= hi]).reshape(-1, 4)
        if len(rows):
            means = rows.mean(axis=0)
            out.append(ThirdSummary(lo + 1, hi, len(rows), *(round(float(m), 3) for m in means)))
    return tuple(out)


def _prepare(out: Path, force: bool) -> None:
    """Refuse a foreign non-empty folder; clear a previous simulation's experiment folders."""
    marker = out / MARKER
    previous: list[str] = []
    if marker.is_file():
        try:
            previous = list(json.loads(marker.read_text(encoding="utf-8"))["experiments"])
        except (OSError, ValueError, KeyError, TypeError) as err:
            msg = f"{marker}: unreadable simulation marker ({err}); delete {out} or pass --force"
            raise OutputNotEmptyError(msg) from err
    foreign = sorted(p.name for p in out.iterdir() if p.name not in _IGNORED and p.name not in previous)
    if foreign and not force:
        msg = (
            f"{out}: not empty and not a previous simulation (holds {', '.join(foreign[:3])}"
            f"{', ...' if len(foreign) > 3 else ''}); choose an empty --out or pass --force to write into it"
        )
        raise OutputNotEmptyError(msg)
    for name in previous:
        target = out / name
        if target.is_dir() and not target.is_symlink():
            shutil.rmtree(target)
    remove_stale_temporaries(out)


def run(config: SimulateConfig) -> SimulateResult:
    """Simulate ``config.participants`` sessions into ``config.out``; ground truth to ``config.truth_out``."""
    out = config.out
    with output_lock(out):
        _prepare(out, config.force)
        truth: list[dict[str, object]] = []
        experiments: set[str] = set()
        trials = rows = 0
        per_trial: list[tuple[int, float, float, float, float]] = []
        design = design_study(config)
        for spec, traits, rng in tqdm(
            design, desc="simulate", unit="participant", disable=not config.progress
        ):
            record = simulate_session(spec, traits, rng)
            write_session(out, record)
            experiments.add(spec.experiment)
            for tr in record.trials:
                truth.append(
                    {
                        "experiment": spec.experiment,
                        "ppid": spec.ppid,
                        "session": spec.session_num,
                        "trial": tr.trial_num,
                        "goal": [float(tr.goal[0]), float(tr.goal[1])],
                        "strategy": spec.strategy.name,
                        "strategy_point": [tr.strategy_point[0], tr.strategy_point[1]],
                    }
                )
                trials += 1
                rows += len(tr.track.t)
                per_trial.append((tr.trial_num, tr.path_length, tr.distance, tr.score, tr.duration))
        truth.sort(key=lambda r: (r["experiment"], r["ppid"], r["session"], r["trial"]))
        atomic_write_json(config.truth_out, {"format": TRUTH_FORMAT, "trials": truth})
        marker = {
            "format": "miracle.simulate_marker/1",
            "experiments": sorted(experiments),
            "participants": config.participants,
            "seed": config.seed,
            "build": config.build,
        }  # never the strategy: the marker sits beside the raw logs
        atomic_write_json(out / MARKER, marker)
    thirds = _thirds(per_trial, config.n_trials)
    return SimulateResult(
        out, config.truth_out, len(design), trials, rows, tuple(sorted(experiments)), thirds
    )
