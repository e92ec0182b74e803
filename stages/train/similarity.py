"""Path similarity in metres: dynamic time warping, discrete Frechet distance, average displacement."""

from __future__ import annotations

import numpy as np

__all__ = ["ade", "dtw", "frechet", "path_length"]


def _dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1)


def dtw(a: np.ndarray, b: np.ndarray) -> float:
    """Mean matched distance of the best monotone alignment: ``D(n, m) / (n + m)`` (DTW, symmetric steps)."""
    d = _dist(a, b)
    acc = np.full((len(a) + 1, len(b) + 1), np.inf)
    acc[0, 0] = 0.0
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            acc[i, j] = d[i - 1, j - 1] + min(acc[i - 1, j], acc[i, j - 1], acc[i - 1, j - 1])
    return float(acc[-1, -1] / (len(a) + len(b)))


def frechet(a: np.ndarray, b: np.ndarray) -> float:
    """Discrete Frechet distance (Eiter and Mannila 1994): the shortest leash over monotone couplings."""
    d = _dist(a, b)
    ca = np.empty_like(d)
    for i in range(len(a)):
        for j in range(len(b)):
            prev = (
                0.0
                if i == 0 and j == 0
                else min(
                    ca[i - 1, j] if i else np.inf,
                    ca[i, j - 1] if j else np.inf,
                    ca[i - 1, j - 1] if i and j else np.inf,
                )
            )
            ca[i, j] = max(prev, d[i, j])
    return float(ca[-1, -1])


def _resample(path: np.ndarray, n: int) -> np.ndarray:
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] == 0:
        return np.repeat(path[:1], n, axis=0)
    u = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(u, s, path[:, 0]), np.interp(u, s, path[:, 1])], axis=-1)


def ade(a: np.ndarray, b: np.ndarray, n: int = 50) -> float:
    """Average displacement between the two paths resampled to ``n`` points evenly along their length."""
    return float(np.linalg.norm(_resample(a, n) - _resample(b, n), axis=1).mean())


def path_length(path: np.ndarray) -> float:
    """Polyline length in metres."""
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
