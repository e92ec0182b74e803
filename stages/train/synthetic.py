"""Synthetic goal-seeking walkers: demonstrations with a known goal for tests, fixtures and the benchmark.

A walker starts at a random point, sees a fly circling a random goal (radius ``fly_radius``, 1 rad/s) and
walks at ``speed`` m/s toward the fly's circle centre with Gaussian heading noise, pausing now and then,
until it is within ``stop_radius`` of the goal (or ``max_s`` seconds pass). Positions are logged at 50 Hz
like a VR headset would, then go through the same :func:`stages.train.demos.demo_from_track` as real
episodes.
"""

from __future__ import annotations

import numpy as np

from stages.common.nav.mdp import Grid
from stages.train.demos import Demo, demo_from_track

__all__ = ["synthetic_demos"]


def _walk(rng: np.random.Generator, grid: Grid, speed: float, noise: float) -> tuple[np.ndarray, ...]:
    w, h = grid.room_size_xy
    lo, hi = np.array([-w / 2 + 0.5, -h / 2 + 0.5]), np.array([w / 2 - 0.5, h / 2 - 0.5])
    start, goal = rng.uniform(lo, hi), rng.uniform(lo, hi)
    rate, max_s, stop_radius, fly_radius = 50.0, 40.0, 0.3, 0.75
    pos, t, pause = start.copy(), 0.0, 0.0
    ts, xs = [0.0], [start.copy()]
    while t < max_s and np.linalg.norm(pos - goal) > stop_radius:
        t += 1.0 / rate
        if pause > 0:
            pause -= 1.0 / rate
        elif rng.random() < 0.01:
            pause = rng.uniform(0.2, 1.5)
        else:
            heading = np.arctan2(*(goal - pos)[::-1]) + rng.normal(0.0, noise)
            pos = np.clip(
                pos + speed / rate * np.array([np.cos(heading), np.sin(heading)]), lo - 0.4, hi + 0.4
            )
        ts.append(t)
        xs.append(pos.copy())
    tt = np.array(ts)
    fly = goal[None, :] + fly_radius * np.stack([np.cos(tt), np.sin(tt)], axis=-1)
    return tt, np.array(xs), fly, goal


def synthetic_demos(
    rng: np.random.Generator,
    n_episodes: int,
    grid: Grid,
    *,
    n_participants: int = 4,
    speed: float = 1.0,
    noise: float = 0.5,
    dt: float = 0.1,
) -> list[Demo]:
    """``n_episodes`` demonstrations, participants ``p-synth-<k>`` in turn, tiers 1-3 in turn."""
    demos = []
    for i in range(n_episodes):
        t, xy, fly, goal = _walk(rng, grid, speed, noise)
        demos.append(
            demo_from_track(
                f"synth_{i:04d}",
                f"p-synth-{i % n_participants}",
                t,
                xy,
                fly,
                grid=grid,
                dt=dt,
                goal_xy=goal,
                goal_source="true_goal",
                tier=1 + (i // n_participants) % 3,
                trial=1 + i // n_participants,
                block_name="training",
            )
        )
    return demos
