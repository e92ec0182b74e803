"""How close a robot's path is to a person's: dynamic time warping and the discrete Frechet distance.

Both paths are first resampled at equal arc-length steps (``step_m``, 0.1 m), so the comparison is of
where each went, not how fast (a person walked DeFINE at up to 2 m/s, the Go1 at 0.5 m/s). Then, with
``d(i, j)`` the distance between point ``i`` of one path and ``j`` of the other:

- ``dtw``: the mean matched distance of the best monotone alignment: ``D(n, m) / K`` with
  ``D(i, j) = d(i, j) + min(D(i-1, j-1), D(i-1, j), D(i, j-1))`` and ``K`` the number of matched pairs
  on that alignment (metres; two parallel lines 0.5 m apart are at 0.5 m);
- ``frechet``: the shortest leash over monotone couplings (Eiter and Mannila 1994),
  ``C(i, j) = max(d(i, j), min(C(i-1, j), C(i, j-1), C(i-1, j-1)))`` (metres).

Where the Frechet distance is attained (:func:`frechet_pair`): the optimal coupling traced back from
``(n, m)`` (each step to the predecessor of least ``C``, ties: the diagonal, then the step along ``a``,
then along ``b``) and the first pair on it whose distance equals the Frechet distance. Robot paths end
where the robot stopped, people walked on past the goal, so the leash is often longest at the end:
:func:`path_distances` reports the person's arc fraction at that pair (``frechet_where``), whether it
lies in the last ``END_FRACTION`` (10%) of the person's arc length (``frechet_at_end``), and the distance
between the two paths' last points (``end_gap_m``).

:func:`likeness_summary` turns a run's per-trial distances into the report's figures: every controller's
against the people, the people's own spread (the ceiling), and the policy's paired differences.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["END_FRACTION", "dtw", "frechet", "frechet_pair", "likeness_summary", "path_distances", "resample"]

END_FRACTION = 0.1  # frechet_at_end: the attaining pair in the last 10% of the person's arc length

CI = Callable[[list[float]], list[float]]


def _arc(p: np.ndarray) -> np.ndarray:
    """Cumulative arc length along ``p (N, 2)``, from 0."""
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])


def resample(path: np.ndarray, step_m: float = 0.1) -> np.ndarray:
    """``path (N, 2)`` at equal arc-length steps of ``step_m`` (its end point kept)."""
    p = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if len(p) < 2:
        return p
    s = _arc(p)
    if s[-1] <= 0:
        return p[:1]
    at = np.append(np.arange(0.0, s[-1], step_m), s[-1])
    return np.stack([np.interp(at, s, p[:, 0]), np.interp(at, s, p[:, 1])], axis=-1)


def _diagonals(n: int, m: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Cells ``(i, j)`` of an ``n`` by ``m`` table (1-based, as in the recurrences) by anti-diagonal
    ``i + j``, in order: every cell's three predecessors lie on the two diagonals before its own."""
    out = []
    for k in range(2, n + m + 1):
        i = np.arange(max(1, k - m), min(n, k - 1) + 1)
        out.append((i, k - i))
    return out


def _table(n: int, m: int, fill: float) -> np.ndarray:
    t = np.full((n + 1, m + 1), fill)
    t[0, 0] = 0.0
    return t


def dtw(a: np.ndarray, b: np.ndarray) -> float:
    """Dynamic time warping distance (module doc), metres. Ties between predecessors go to the diagonal,
    then the step along ``a``, then the step along ``b`` (they set ``K``, not ``D``)."""
    n, m = len(a), len(b)
    d = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
    total, pairs = _table(n, m, np.inf), np.zeros((n + 1, m + 1))
    for i, j in _diagonals(n, m):  # one anti-diagonal at a time, vectorised along it
        diag, up, left = total[i - 1, j - 1], total[i - 1, j], total[i, j - 1]
        take_diag = (diag <= up) & (diag <= left)
        take_up = ~take_diag & (up <= left)
        best = np.where(take_diag, diag, np.where(take_up, up, left))
        count = np.where(take_diag, pairs[i - 1, j - 1], np.where(take_up, pairs[i - 1, j], pairs[i, j - 1]))
        total[i, j], pairs[i, j] = d[i - 1, j - 1] + best, count + 1
    return float(total[n, m] / pairs[n, m])


def _leash(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The Frechet table ``C`` (1-based, module doc) and the point distances ``d``."""
    n, m = len(a), len(b)
    d = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
    c = _table(n, m, np.inf)
    for i, j in _diagonals(n, m):
        prev = np.minimum(np.minimum(c[i - 1, j], c[i, j - 1]), c[i - 1, j - 1])
        c[i, j] = np.maximum(d[i - 1, j - 1], prev)
    return c, d


def frechet(a: np.ndarray, b: np.ndarray) -> float:
    """Discrete Frechet distance (module doc), metres."""
    c, _ = _leash(a, b)
    return float(c[len(a), len(b)])


def frechet_pair(a: np.ndarray, b: np.ndarray) -> tuple[float, int, int]:
    """The discrete Frechet distance and the pair ``(i, j)`` (0-based: ``a[i]``, ``b[j]``) attaining it:
    the first such pair on the optimal coupling traced back from the end (module doc)."""
    c, d = _leash(a, b)
    n, m = len(a), len(b)
    i, j, path = n, m, [(n - 1, m - 1)]
    while (i, j) != (1, 1):
        steps = ((i - 1, j - 1), (i - 1, j), (i, j - 1))  # min keeps the first of equals: the tie order
        i, j = min(steps, key=lambda s: c[s])
        path.append((i - 1, j - 1))
    path.reverse()
    k = int(np.argmax([d[p] for p in path]))
    return float(c[n, m]), *path[k]


def path_distances(robot: np.ndarray, human: np.ndarray, step_m: float = 0.1) -> dict[str, Any]:
    """Between two paths after resampling (module doc): ``dtw_m``, ``frechet_m``, ``frechet_where`` (the
    person's arc-length fraction at the pair attaining the Frechet distance, 0 at their start, 1 at their
    end; 1 for a person who did not move), ``frechet_at_end`` (``frechet_where >= 1 - END_FRACTION``:
    attained in the last 10% of the person's path) and ``end_gap_m`` (from the robot's last point to the
    person's last point)."""
    a, b = resample(robot, step_m), resample(human, step_m)
    fre, _, j = frechet_pair(a, b)
    s = _arc(b)
    where = round(float(s[j] / s[-1]) if s[-1] > 0 else 1.0, 3)
    return {
        "dtw_m": round(dtw(a, b), 4),
        "frechet_m": round(fre, 4),
        "frechet_at_end": bool(where >= 1.0 - END_FRACTION),
        "frechet_where": where,
        "end_gap_m": round(float(np.hypot(*(a[-1] - b[-1]))), 4),
    }


def _mean(values: list[float]) -> float:
    return round(sum(values) / len(values), 4) if values else 0.0


def _figure(got: list[dict[str, Any]], ci: CI) -> dict[str, Any]:
    """Mean DTW and Frechet distance with intervals; where every trial has them (reports from before
    they were measured do not), how many trials' Frechet distance is attained at the end (count and
    share) and the mean end gap with its interval."""
    dtw, fre = [g["dtw_m"] for g in got], [g["frechet_m"] for g in got]
    out = {
        "episodes": len(dtw),
        "dtw_m": _mean(dtw),
        "dtw_ci95": ci(dtw),
        "frechet_m": _mean(fre),
        "frechet_ci95": ci(fre),
    }
    if got and all("frechet_at_end" in g and "end_gap_m" in g for g in got):
        at_end, gap = sum(bool(g["frechet_at_end"]) for g in got), [g["end_gap_m"] for g in got]
        out.update(
            frechet_at_end=at_end,
            frechet_at_end_share=round(at_end / len(got), 4),
            end_gap_m=_mean(gap),
            end_gap_ci95=ci(gap),
        )
    return out


def likeness_summary(records: list[dict[str, Any]], controllers: list[str], ci: CI) -> dict[str, Any]:
    """The human-likeness of a run, over its scenarios built from human trials (``records`` with a
    ``likeness`` entry; ``ci`` gives a 95% interval of a list's mean):

    - ``likeness[controller]``: mean DTW and Frechet distance to the person's path, with intervals; and
      where the trials have them, ``frechet_at_end`` (how many trials' Frechet distance is attained in
      the last 10% of the person's path), ``frechet_at_end_share`` (that over the trials), ``end_gap_m``
      (the mean distance between the robot's and the person's last points) and ``end_gap_ci95``;
    - ``likeness_people``: how many trials, people and layouts, and the people's own spread (the ceiling:
      each trial's person against another person on the same layout, start and goal, where there is one);
    - ``likeness_paired[controller]``: the policy's distance minus the controller's on the same trials,
      with intervals (negative: the policy is closer to the people), and ``people``: the policy's minus
      the people's own spread on the trials that have a peer (positive: how far the policy is from the
      ceiling).

    Empty when no record has a human trial."""
    rows = [r for r in records if "likeness" in r]
    if not rows:
        return {}
    out: dict[str, Any] = {"likeness": {}, "likeness_paired": {}}
    for c in controllers:
        got = [r["likeness"][c] for r in rows if c in r["likeness"]]
        if got:
            out["likeness"][c] = _figure(got, ci)
    humans = [r.get("human", {}) for r in rows]
    peers = [(r, h["people"]) for r, h in zip(rows, humans, strict=True) if h.get("people")]
    out["likeness_people"] = {
        "trials": len(rows),
        "participants": len({h["person"] for h in humans if "person" in h}),
        "layouts": len({h["layout"] for h in humans if h.get("layout")}),
        "with_peer": len(peers),
        "held_out": next((str(h["held_out"]) for h in humans if h.get("held_out")), ""),
        **({"people": _figure([p for _, p in peers], ci)} if peers else {}),
    }  # fmt: skip
    if "policy" not in out["likeness"]:
        return out
    pairs: dict[str, list[tuple[dict[str, float], dict[str, float]]]] = {
        c: [(r["likeness"]["policy"], r["likeness"][c]) for r in rows if {"policy", c} <= set(r["likeness"])]
        for c in controllers
        if c != "policy"
    }
    pairs["people"] = [(r["likeness"]["policy"], p) for r, p in peers if "policy" in r["likeness"]]
    for c, both in pairs.items():
        if both:
            dtw = [a["dtw_m"] - b["dtw_m"] for a, b in both]
            fre = [a["frechet_m"] - b["frechet_m"] for a, b in both]
            out["likeness_paired"][c] = {
                "trials": len(both),
                "dtw_difference_m": _mean(dtw),
                "dtw_ci95": ci(dtw),
                "frechet_difference_m": _mean(fre),
                "frechet_ci95": ci(fre),
            }
    return out
