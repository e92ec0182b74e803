"""Demonstrations: an episode's track as cell moves on the grid, plus its stay timing.

The track ``xy (N, 2)`` is resampled at ``dt`` seconds (default 0.1 s, the paper's step) by linear
interpolation of the recorded positions; each sample is mapped to its cell. Consecutive samples in the same
cell are a *stay* (counted, not kept as a move); a change of cell is a move (a jump over more than one cell
in one step, e.g. a teleport, is filled by unit moves toward the new cell, diagonal first). The episode
ends with one exit in its last cell.

The episode's stimulus is what the participant could see of it:
:class:`~stages.common.nav.observation.Sightings`,
every sample of every fly shown, marked in or out of the field of view from the logged pose and yaw
(``stages.common.nav.observation``). The sightings reward reads the in-view samples
(``stages.train.sightdata``); the circle-fit ablation (``--features circle``) reads the cue of the first
fly shown (in DeFINE's goal order), from its in-view samples (``stimulus``). Both are computed causally
when the demonstrations are encoded: nothing after the step, nothing from the goal. An episode without a
single finite fly sample (e.g. an ``ambiguous`` goal, no fly track) raises :class:`NoCueError`; the loader
leaves it out and counts it. Each episode carries its own grid (``grid``: its room at a fixed number of
cells per side), so rooms of different sizes train together.

Ground truth for evaluation: ``meta["true_goal"]`` (a simulator's) where present, else
``meta["active_goal"]`` (DeFINE's resolved goal), else none.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from stages.common.nav.belief import StimulusTrack, observe
from stages.common.nav.mdp import MOVES, Grid
from stages.common.nav.observation import Sightings, ViewSpec, episode_flies, sightings_from_episode
from stages.train.errors import DemoError, NoCueError

__all__ = [
    "Demo",
    "EpisodeLike",
    "NoCueError",
    "content_digest",
    "content_order",
    "demo_from_episode",
    "demo_from_track",
    "resample",
]

_MOVE_INDEX = {m: i for i, m in enumerate(MOVES)}


class EpisodeLike(Protocol):
    """What ``stages.common.io.episode_io.read_episode`` returns (only these fields are used)."""

    @property
    def path(self) -> Any: ...
    @property
    def meta(self) -> dict[str, Any]: ...
    @property
    def t(self) -> np.ndarray: ...
    @property
    def xy(self) -> np.ndarray: ...
    @property
    def stimulus_xy(self) -> np.ndarray: ...
    @property
    def yaw(self) -> np.ndarray: ...


@dataclass(frozen=True)
class Demo:
    """One episode as a move sequence ``states[0] -moves[0]-> ... states[L]`` then exit."""

    episode_id: str
    participant: str
    states: np.ndarray
    moves: np.ndarray
    stimulus: StimulusTrack
    t0: float
    n_steps: int
    n_stays: int
    track_xy: np.ndarray
    goal_xy: np.ndarray | None = None
    goal_source: str = "none"
    tier: int | None = None
    trial: int = 0
    block_name: str = ""
    info: dict[str, Any] = field(default_factory=dict)
    grid: Grid | None = None
    sightings: Sightings | None = None

    def __post_init__(self) -> None:
        if self.states.ndim != 1 or self.moves.shape != (self.states.shape[0] - 1,):
            msg = (
                f"{self.episode_id}: states {self.states.shape}, moves {self.moves.shape}: need (L+1,), (L,)"
            )
            raise DemoError(msg)
        if self.n_steps != self.n_stays + self.moves.shape[0]:
            msg = f"{self.episode_id}: {self.n_steps} steps != {self.n_stays} stays + {self.n_moves} moves"
            raise DemoError(msg)

    @property
    def n_moves(self) -> int:
        return int(self.moves.shape[0])

    @property
    def seen(self) -> Sightings:
        """The in-view sightings (every fly shown)."""
        if self.sightings is None:
            raise DemoError(f"{self.episode_id}: no sightings; re-make the demo with demo_from_track")
        return self.sightings.seen()


def resample(t: np.ndarray, xy: np.ndarray, dt: float) -> np.ndarray:
    """``xy`` linearly interpolated at ``t[0], t[0] + dt, ...`` up to ``t[-1]`` (at least one sample)."""
    t = np.asarray(t, dtype=np.float64)
    grid_t = t[0] + dt * np.arange(int(np.floor((t[-1] - t[0]) / dt + 1e-9)) + 1)
    return np.stack([np.interp(grid_t, t, xy[:, 0]), np.interp(grid_t, t, xy[:, 1])], axis=-1)


def _cell_path(cells: np.ndarray) -> tuple[list[tuple[int, int]], list[int], int]:
    """Cells ``(N, 2)`` -> visited cells, move indices and the number of stays."""
    path = [(int(cells[0, 0]), int(cells[0, 1]))]
    moves: list[int] = []
    stays = 0
    for cx, cy in cells[1:]:
        if (cx, cy) == path[-1]:
            stays += 1
            continue
        while path[-1] != (cx, cy):
            x, y = path[-1]
            step = (int(np.sign(cx - x)), int(np.sign(cy - y)))
            moves.append(_MOVE_INDEX[step])
            path.append((x + step[0], y + step[1]))
    return path, moves, stays


def demo_from_track(
    episode_id: str,
    participant: str,
    t: np.ndarray,
    xy: np.ndarray,
    stimulus_track: np.ndarray,
    *,
    grid: Grid,
    dt: float = 0.1,
    sightings: Sightings | None = None,
    **extra: Any,
) -> Demo:
    """A :class:`Demo` from a raw track (see the module doc); ``extra`` fills the optional fields.

    ``sightings``: the episode's observation stream; by default ``stimulus_track`` (one fly, at the track's
    times) with every sample in view (synthetic walkers, tests)."""
    t, xy = np.asarray(t, dtype=np.float64), np.asarray(xy, dtype=np.float64)
    if t.ndim != 1 or xy.shape != (t.shape[0], 2) or t.shape[0] < 2:
        raise DemoError(f"{episode_id}: need t (N,) and xy (N, 2) with N >= 2, got {t.shape} and {xy.shape}")
    if np.any(np.diff(t) < 0) or not np.all(np.isfinite(xy)):
        raise DemoError(
            f"{episode_id}: time goes backwards or positions are not finite; re-ingest the episode"
        )
    track = resample(t, xy, dt)
    path, moves, stays = _cell_path(grid.cell_xy(track))
    states = np.array([y * grid.nx + x for x, y in path], dtype=np.int64)
    if sightings is None:
        fly = np.asarray(stimulus_track, dtype=np.float64).reshape(-1, 2)
        sightings = sightings_from_episode([(t, fly)], t, xy, np.zeros_like(t), ViewSpec(180.0))
    if len(sightings) == 0:
        raise NoCueError(f"{episode_id}: no finite stimulus positions (no /stimulus/pose track to observe)")
    first = sightings.in_view & (sightings.fly == 0)
    seen = observe(sightings.t, sightings.xy, first)
    n_steps = stays + len(moves)
    return Demo(
        episode_id=episode_id,
        participant=participant,
        states=states,
        moves=np.array(moves, dtype=np.int64),
        stimulus=seen,
        t0=float(t[0]),
        n_steps=n_steps,
        n_stays=stays,
        track_xy=track,
        grid=grid,
        sightings=sightings,
        **extra,
    )


def _truth(meta: dict[str, Any]) -> tuple[np.ndarray | None, str]:
    for key in ("true_goal", "active_goal"):
        value = meta.get(key)
        if value is not None:
            return np.asarray(value, dtype=np.float64).reshape(2), key
    return None, "none"


def demo_from_episode(
    episode: EpisodeLike, grid: Grid, dt: float = 0.1, tier: int | None = None, view: ViewSpec | None = None
) -> Demo:
    """A :class:`Demo` of an ingested episode (``tier`` from the manifest, which is authoritative); its
    sightings: every fly the episode shows, in or out of ``view`` from the logged pose and yaw."""
    meta = episode.meta
    goal, source = _truth(meta)
    sightings = sightings_from_episode(episode_flies(episode), episode.t, episode.xy, episode.yaw, view)
    return demo_from_track(
        str(meta.get("episode_id", episode.path)),
        str(meta.get("participant", "")),
        episode.t,
        episode.xy,
        episode.stimulus_xy,
        grid=grid,
        dt=dt,
        sightings=sightings,
        goal_xy=goal,
        goal_source=source,
        tier=tier,
        trial=int(meta.get("trial", 0)),
        block_name=str(meta.get("block_name", "")),
        info={
            "room_size": meta.get("room_size"),
            "score": meta.get("score"),
            "scenario": meta.get("scenario"),
            "layout": meta.get("layout"),  # the folds hold layouts out (stages.train.cv.layout_of)
            "goals": meta.get("goals"),
            "strategy_point": meta.get("true_strategy_point"),  # simulated truth: strategy_success
        },
    )


def content_digest(demo: Demo) -> str:
    """A digest of what the person did and saw: the cells, moves, resampled track, stay timing, trial and
    every fly sample, never the pseudonym, the episode id or the file. Two keys give the same digests."""
    h = hashlib.sha256()
    for a in (demo.states, demo.moves, demo.track_xy):
        h.update(np.ascontiguousarray(a).tobytes())
    seen = demo.sightings
    if seen is not None:
        for a in (seen.t, seen.xy, seen.fly, seen.in_view):
            h.update(np.ascontiguousarray(a).tobytes())
    h.update(repr((demo.n_steps, demo.n_stays, demo.trial, demo.block_name, demo.tier)).encode())
    return h.hexdigest()


def content_order(demos: Iterable[Demo]) -> list[Demo]:
    """``demos`` in the order of their :func:`content_digest`: the order training draws its minibatches
    from, so a new pseudonym key (which renames people and so reorders the manifest) trains the same
    model. Equal digests are the same data, so their order cannot change the result."""
    return sorted(demos, key=content_digest)
