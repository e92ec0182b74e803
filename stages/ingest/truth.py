"""The simulator's ground truth (``miracle simulate --truth-out``): each trial's goal and the person's intent.

Format ``miracle.ground_truth/2``: ``{"format", "trials": [{"experiment", "ppid", "session", "trial",
"goal": [x, z_define], "strategy": name, "strategy_point": [x, z_define]}]}``; version 1 has ``goal`` only
(its trials get no strategy). Joined on ``(experiment folder, ppid folder, session, trial)``; points become
room-frame ``[x, y]`` (``y`` = DeFINE ``z``): ``true_goal``, ``true_strategy``, ``true_strategy_point``.
Real recordings have no ground truth.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from stages.ingest.errors import RawFolderError

__all__ = ["TRUTH_FORMAT", "TRUTH_FORMATS", "TrialTruth", "TruthKey", "load_truth"]

TRUTH_FORMAT = "miracle.ground_truth/2"
#: The versions read: 1 (goal only) and 2 (goal, strategy and strategy point).
TRUTH_FORMATS = ("miracle.ground_truth/1", TRUTH_FORMAT)
TruthKey = tuple[str, str, int, int]
_STRATEGY = re.compile(r"[a-z]{1,16}")


@dataclass(frozen=True)
class TrialTruth:
    """A trial's ground truth: the goal and (version 2) the person's strategy and where they meant to end."""

    goal: tuple[float, float]
    strategy: str | None = None
    strategy_point: tuple[float, float] | None = None


def _bad(path: Path, what: str) -> RawFolderError:
    return RawFolderError(f"--truth {path}: {what}; pass the file `miracle simulate --truth-out` wrote")


def _point(value: Any) -> tuple[float, float]:
    x, y = (float(v) for v in value)
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError("non-finite")
    return x, y


def _entry(item: Any, version: str) -> tuple[TruthKey, TrialTruth]:
    key = (str(item["experiment"]), str(item["ppid"]), int(item["session"]), int(item["trial"]))
    goal = _point(item["goal"])
    if version == TRUTH_FORMATS[0]:
        return key, TrialTruth(goal)
    strategy = item["strategy"]
    if not isinstance(strategy, str) or not _STRATEGY.fullmatch(strategy):
        raise ValueError("strategy")
    return key, TrialTruth(goal, strategy, _point(item["strategy_point"]))


def load_truth(path: Path | None) -> dict[TruthKey, TrialTruth]:
    """``(experiment, ppid, session, trial) -> TrialTruth``; empty without a file."""
    if path is None:
        return {}
    try:
        doc = json.loads(Path(path).read_bytes())
    except FileNotFoundError as err:
        raise _bad(path, "no such file") from err
    except (OSError, ValueError, RecursionError) as err:
        raise _bad(path, f"not readable JSON ({type(err).__name__})") from err
    if (
        not isinstance(doc, dict)
        or doc.get("format") not in TRUTH_FORMATS
        or not isinstance(doc.get("trials"), list)
    ):
        raise _bad(path, f"not a {' or '.join(TRUTH_FORMATS)} document")
    truth: dict[TruthKey, TrialTruth] = {}
    for n, item in enumerate(doc["trials"]):
        try:
            key, value = _entry(item, doc["format"])
        except (KeyError, TypeError, ValueError) as err:
            more = ", strategy, strategy_point[x, z]" if doc["format"] == TRUTH_FORMAT else ""
            msg = f"trial entry {n} lacks experiment/ppid/session/trial or a finite goal[x, z]{more}"
            raise _bad(path, msg) from err
        truth[key] = value
    return truth
