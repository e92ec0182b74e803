"""How close a robot's path is to a person's: dynamic time warping and the discrete Frechet distance.

Both paths are first resampled at equal arc-length steps (``step_m``, 0.1 m), so the comparison is of
where each went, not how fast (a person walked DeFINE at up to 2 m/s, the Go1 at 0.5 m/s). Then, with
``d(i, j)`` the distance between point ``i`` of one path and ``j`` of the other:

- ``dtw``: the mean matched distance of the best monotone alignment: ``D(n, m) / K`` with
  ``D(i, j) = d(i, j) + min(D(i-1, j-1), D(i-1, j), D(i, j-1))`` and ``K`` the number of matched pairs
  on that alignment (metres; two parallel lines 0.5 m apart are at 0.5 m);
- ``frechet``: the shortest leash over monotone couplings (Eiter and Mannila 1994),
  ``C(i, j) = max(d(i, j), min(C(i-1, j), C(i, j-1), C(i-1, j-1)))`` (metres).
"""

from __future__ import annotations

import numpy as np

__all__ = ["dtw", "frechet", "path_distances", "resample"]


def resample(path: np.ndarray, step_m: float = 0.1) -> np.ndarray:
    """``path (N, 2)`` at equal arc-length steps of ``step_m`` (its end point kept)."""
    p = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if len(p) < 2:
        return p
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    if s[-1] <= 0:
        return p[:1]
    at = np.append(np.arange(0.0, s[-1], step_m), s[-1])
    return np.stack([np.interp(at, s, p[:, 0]), np.interp(at, s, p[:, 1])], axis=-1)


def _cost(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out: np.ndarray = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
    return out


def dtw(a: np.ndarray, b: np.ndarray) -> float:
    """Dynamic time warping distance (module doc), metres."""
    d = _cost(a, b).tolist()
    m = len(b)
    inf = float("inf")
    prev, sprev = [0.0] + [inf] * m, [0] * (m + 1)
    for i in range(len(a)):
        row, srow, cost = [inf] * (m + 1), [0] * (m + 1), d[i]
        for j in range(1, m + 1):
            diag, up, left = prev[j - 1], prev[j], row[j - 1]
            if diag <= up and diag <= left:
                best, n = diag, sprev[j - 1]
            elif up <= left:
                best, n = up, sprev[j]
            else:
                best, n = left, srow[j - 1]
            row[j], srow[j] = cost[j - 1] + best, n + 1
        prev, sprev = row, srow
    return float(prev[m] / sprev[m])


def frechet(a: np.ndarray, b: np.ndarray) -> float:
    """Discrete Frechet distance (module doc), metres."""
    d = _cost(a, b).tolist()
    m = len(b)
    inf = float("inf")
    prev = [0.0] + [inf] * m
    for i in range(len(a)):
        row, cost = [inf] * (m + 1), d[i]
        for j in range(1, m + 1):
            row[j] = max(cost[j - 1], min(prev[j], row[j - 1], prev[j - 1]))
        prev = row
    return float(prev[m])


def path_distances(robot: np.ndarray, human: np.ndarray, step_m: float = 0.1) -> dict[str, float]:
    """``{"dtw_m", "frechet_m"}`` between two paths after resampling (module doc)."""
    a, b = resample(robot, step_m), resample(human, step_m)
    return {"dtw_m": round(dtw(a, b), 4), "frechet_m": round(frechet(a, b), 4)}
