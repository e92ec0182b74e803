"""The fly's nominal track, reconstructed (DeFINE does not log it).

DeFINE moves the fly around the active goal ``(g_x, g_z)`` at Unity time ``T`` (``Time.time``, the raw
``time`` column) as ``x = g_x + r cos(s T)``, ``z = g_z + r sin(s T)`` with ``r`` the block's fly radius
(``fly_training_radius`` or ``fly_test_radius``) and ``s`` = ``fly_speed``; it adds a small random radial
and height jitter that cannot be recovered, so the nominal circle is what we write, marked reconstructed.
Room frame: ``x`` = DeFINE x, ``y`` = DeFINE z.
"""

from __future__ import annotations

import numpy as np

__all__ = ["reconstruct_fly"]


def reconstruct_fly(
    t_raw: np.ndarray, center: tuple[float, float] | None, radius: float | None, speed: float | None
) -> np.ndarray:
    """(N, 2) fly positions at raw times ``t_raw``; NaN rows where the centre, radius or speed is unknown
    or the result is not finite."""
    t_raw = np.asarray(t_raw, dtype=np.float64)
    if center is None or radius is None or speed is None:
        return np.full((t_raw.size, 2), np.nan)
    with np.errstate(over="ignore", invalid="ignore"):  # absurd settings give inf/NaN: not reconstructable
        phase = t_raw * speed
        xy = np.column_stack((center[0] + radius * np.cos(phase), center[1] + radius * np.sin(phase)))
    xy[~np.all(np.isfinite(xy), axis=1)] = np.nan
    return xy
