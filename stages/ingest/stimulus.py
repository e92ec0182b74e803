"""A fly's track, reconstructed (DeFINE does not log it), with DeFINE's own motion.

DeFINE moves each goal's fly around its goal ``(g_x, g_z)`` at Unity time ``T`` (``Time.time``, the raw
``time`` column) on the circle ``x = g_x + r cos(s T)``, ``z = g_z + r sin(s T)`` (``r`` the block's fly
radius, ``s`` = ``fly_speed``) plus a bounded random radial and height walk (``fly_offset``,
``fly_offset_step_size``, ``fly_min_height`` .. ``fly_max_height``): :mod:`stages.common.nav.stimulus`, the
same model the simulator's participants see. The walk cannot be recovered, so one realisation is written,
seeded by :func:`~stages.common.nav.stimulus.fly_seed` from the scenario, session, trial, goal index and the
trial's first raw time (no personal data, independent of the pseudonym key: reruns give the same bytes), and
the episode says ``reconstructed``. Which flies a trial showed is :func:`stages.ingest.assemble.flies_shown`.
Settings without the jitter keys give the nominal circle at the nominal height. Room frame: ``x`` = DeFINE
x, ``y`` = DeFINE z.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from schemas.errors import ConfigError
from stages.common.nav.stimulus import MAX_METRES, FlySpec, fly_seed, fly_track
from stages.ingest.settings import SessionSettings

__all__ = ["FlyReconstruction", "fly_spec", "reconstruct_fly"]


@dataclass(frozen=True)
class FlyReconstruction:
    """``xy (N, 2)`` (NaN rows where not reconstructable) and ``height (N,)`` at the movement rows."""

    xy: np.ndarray
    height: np.ndarray


def fly_spec(settings: SessionSettings, radius: float | None) -> FlySpec | None:
    """The block's fly from the settings, or None when the radius or speed is unknown or unusable."""
    if radius is None or settings.fly_speed is None:
        return None
    low, high = settings.fly_min_height, settings.fly_max_height
    if low is None or high is None or low > high or max(abs(low), abs(high)) > MAX_METRES:
        nominal = settings.fly_height  # unusable heights: the nominal one if usable, else 0 (as version 1)
        low = high = nominal if nominal is not None and abs(nominal) <= MAX_METRES else 0.0
    try:
        return FlySpec(
            radius=radius,
            speed=settings.fly_speed,
            offset=settings.fly_offset or 0.0,
            step=settings.fly_offset_step or 0.0,
            min_height=low,
            max_height=high,
        )
    except ConfigError:
        return None


def reconstruct_fly(
    t_raw: np.ndarray,
    center: tuple[float, float] | None,
    spec: FlySpec | None,
    trial_key: tuple[str, int, int, int | None],
) -> FlyReconstruction:
    """The fly at raw times ``t_raw`` (the walk starts at ``t_raw[0]``); ``trial_key`` is ``(scenario,
    session, trial, goal_index)`` for the seed. NaN rows where the centre or the settings are unknown or the
    result is not finite (absurd settings)."""
    t_raw = np.asarray(t_raw, dtype=np.float64)
    unknown = FlyReconstruction(np.full((t_raw.size, 2), np.nan), np.zeros(t_raw.size))
    if center is None or spec is None or t_raw.size == 0:
        return unknown
    scenario, session, trial, goal_index = trial_key
    t0 = float(t_raw[0])
    seed = fly_seed(scenario, session, trial, -1 if goal_index is None else goal_index, t0)
    with np.errstate(over="ignore", invalid="ignore"):  # absurd settings give inf/NaN: not reconstructable
        try:
            track = fly_track(t_raw, t0, center, spec, seed)
        except ConfigError:  # a span longer than the walk's limit, or non-finite times
            return unknown
    xy = track.xy.copy()
    bad = ~np.all(np.isfinite(xy), axis=1) | ~np.isfinite(track.height)
    xy[bad] = np.nan
    return FlyReconstruction(xy, np.where(bad, 0.0, track.height))
