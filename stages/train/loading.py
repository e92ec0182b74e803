"""Reading a tiered dataset into demonstrations (episodes are read in parallel, results in manifest order).

An episode without a usable cue (:class:`~stages.train.errors.NoCueError`, e.g. an ``ambiguous`` goal and
so no fly track) does not stop the run: it is left out and listed with its reason.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from tqdm.auto import tqdm

from stages.common.io.episode_io import read_episode, read_manifest
from stages.common.nav.mdp import Grid
from stages.common.runner.executor import ExecutorSpec, map_ordered
from stages.train.demos import Demo, demo_from_episode
from stages.train.errors import DemoError, NoCueError

__all__ = ["Excluded", "load_demos"]


def _room(meta_room: list[float] | None, where: str) -> tuple[float, float]:
    if not meta_room or len(meta_room) != 3:
        raise DemoError(f"{where}: metadata room_size {meta_room!r} is not [width, height, depth]; re-ingest")
    return float(meta_room[0]), float(meta_room[2])  # DeFINE order: x width, y height, z depth


@dataclass(frozen=True)
class Excluded:
    """An episode left out of training and evaluation, and why."""

    episode: str
    reason: str


def _load_one(item: tuple[Path, int, float, float]) -> tuple[Demo | Excluded, tuple[float, float]]:
    path, tier, cell, dt = item
    episode = read_episode(path)
    room = _room(episode.meta.get("room_size"), str(path))
    try:
        return demo_from_episode(episode, Grid(room, cell), dt, tier), room
    except NoCueError:
        name = str(episode.meta.get("episode_id", path.name))
        why = episode.meta.get("goal_resolution", "unknown")
        return Excluded(name, f"no stimulus samples to observe (goal_resolution {why})"), room


def load_demos(
    dataset: Path, *, cell_size_m: float, dt: float, workers: int = 2, progress: bool = True
) -> tuple[list[Demo], Grid, list[Excluded]]:
    """Every episode of ``dataset`` as a :class:`Demo` with its manifest tier, the shared grid and the
    episodes left out (module doc)."""
    manifest = read_manifest(dataset)
    entries = manifest["episodes"]
    untiered = [e["path"] for e in entries if not isinstance(e.get("tier"), int)]
    if untiered:
        msg = f"{dataset}: {len(untiered)} episodes have no tier (e.g. {untiered[0]})"
        msg += f"; run `miracle tiers {dataset}` first"
        raise DemoError(msg)
    items = [(Path(dataset) / e["path"], int(e["tier"]), cell_size_m, dt) for e in entries]
    with tqdm(total=len(items), desc="train: read episodes", unit="ep", disable=not progress) as bar:
        loaded = map_ordered(
            _load_one,
            items,
            ExecutorSpec("local", workers=workers),
            progress=bar.update,
            describe=lambda it: it[0].name,
        )
    rooms = sorted({room for _, room in loaded})
    if len(rooms) != 1:
        raise DemoError(
            f"{dataset}: episodes come from rooms of different sizes {rooms}; train on one room size"
        )
    demos = [d for d, _ in loaded if isinstance(d, Demo)]
    excluded = [d for d, _ in loaded if isinstance(d, Excluded)]
    return demos, Grid(rooms[0], cell_size_m), excluded
