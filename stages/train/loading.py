"""Reading a tiered dataset into demonstrations (episodes are read in parallel, results in manifest order).

Each episode gets the grid of its own room: ``cells`` cells along the longer side (the paper's 20 x 20 =
400 states for a square room, cell size = room / 20), so rooms of different sizes train together; every
grid must have the same shape (a square room of any size does), else the loader refuses in one line.

An episode without a usable cue (:class:`~stages.train.errors.NoCueError`, e.g. an ``ambiguous`` goal and
so no fly track) does not stop the run: it is left out and listed with its reason.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from tqdm.auto import tqdm

from stages.common.io.episode_io import read_episode, read_manifest
from stages.common.nav.mdp import Grid
from stages.common.nav.observation import ViewSpec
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


def _load_one(
    item: tuple[Path, int, int, float, ViewSpec],
) -> tuple[Demo | Excluded, tuple[int, int]]:
    path, tier, cells, dt, view = item
    episode = read_episode(path)
    grid = Grid.for_room(_room(episode.meta.get("room_size"), str(path)), cells)
    room = (grid.nx, grid.ny)
    try:
        return demo_from_episode(episode, grid, dt, tier, view), room
    except NoCueError:
        name = str(episode.meta.get("episode_id", path.name))
        why = episode.meta.get("goal_resolution", "unknown")
        return Excluded(name, f"no stimulus samples to observe (goal_resolution {why})"), room


def load_demos(
    dataset: Path,
    *,
    cells: int,
    dt: float,
    view: ViewSpec | None = None,
    workers: int = 2,
    progress: bool = True,
) -> tuple[list[Demo], Grid, list[Excluded]]:
    """Every episode of ``dataset`` as a :class:`Demo` with its manifest tier and its room's grid, the grid
    of the first episode (all share its shape) and the episodes left out (module doc)."""
    manifest = read_manifest(dataset)
    entries = manifest["episodes"]
    untiered = [e["path"] for e in entries if not isinstance(e.get("tier"), int)]
    if untiered:
        msg = f"{dataset}: {len(untiered)} episodes have no tier (e.g. {untiered[0]})"
        msg += f"; run `miracle tiers {dataset}` first"
        raise DemoError(msg)
    view = view or ViewSpec()
    items = [(Path(dataset) / e["path"], int(e["tier"]), cells, dt, view) for e in entries]
    with tqdm(total=len(items), desc="train: read episodes", unit="ep", disable=not progress) as bar:
        loaded = map_ordered(
            _load_one,
            items,
            ExecutorSpec("local", workers=workers),
            progress=bar.update,
            describe=lambda it: it[0].name,
        )
    shapes = sorted({shape for _, shape in loaded})
    if len(shapes) != 1:
        raise DemoError(
            f"{dataset}: rooms of different shapes give grids of {shapes} cells; train on rooms of one "
            "aspect ratio (any size)"
        )
    demos = [d for d, _ in loaded if isinstance(d, Demo)]
    excluded = [d for d, _ in loaded if isinstance(d, Excluded)]
    if not demos:
        raise DemoError(f"{dataset}: no episode has a fly to observe; nothing to train on")
    return demos, demos[0].grid or Grid((1.0, 1.0), 0.5), excluded
