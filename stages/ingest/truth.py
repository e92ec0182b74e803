"""The simulator's ground truth (``miracle simulate --truth-out``): the true goal of each trial.

Format ``{"format": "miracle.ground_truth/1", "trials": [{"experiment", "ppid", "session", "trial",
"goal": [x, z_define]}]}``. Joined on ``(experiment folder, ppid folder, session, trial)``; the goal becomes
``true_goal = [x, y]`` in the room frame (``y`` = DeFINE ``z``). Real recordings have no ground truth.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from stages.ingest.errors import RawFolderError

__all__ = ["TRUTH_FORMAT", "TruthKey", "load_truth"]

TRUTH_FORMAT = "miracle.ground_truth/1"
TruthKey = tuple[str, str, int, int]


def _bad(path: Path, what: str) -> RawFolderError:
    return RawFolderError(f"--truth {path}: {what}; pass the file `miracle simulate --truth-out` wrote")


def load_truth(path: Path | None) -> dict[TruthKey, tuple[float, float]]:
    """``(experiment, ppid, session, trial) -> (x, y)``; empty without a file."""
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
        or doc.get("format") != TRUTH_FORMAT
        or not isinstance(doc.get("trials"), list)
    ):
        raise _bad(path, f"not a {TRUTH_FORMAT} document")
    truth: dict[TruthKey, tuple[float, float]] = {}
    for n, item in enumerate(doc["trials"]):
        try:
            key = (str(item["experiment"]), str(item["ppid"]), int(item["session"]), int(item["trial"]))
            x, y = (float(v) for v in item["goal"])
        except (KeyError, TypeError, ValueError) as err:
            raise _bad(path, f"trial entry {n} lacks experiment/ppid/session/trial/goal[x, z]") from err
        if not (math.isfinite(x) and math.isfinite(y)):
            raise _bad(path, f"trial entry {n} has a non-finite goal")
        truth[key] = (x, y)
    return truth
