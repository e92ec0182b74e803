"""``figures/paths.png``: every participant path of the dataset, training and test block side by side.

Drawn from the bundle's own episode files (already hash-checked against the manifest when copied), reading
only the ``/participant/pose`` channel; paths are coloured by curriculum tier when tiers exist, else by
participant. Goals are the ``goals`` of the episodes' metadata, the room outline its ``room_size`` (DeFINE
order width, height, depth: x extent = width, y extent = depth, centred on the origin). Rendered with the
Agg canvas and no timestamp, so the same data gives the same bytes.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle
from mcap.reader import make_reader

from stages.common.io.atomic import atomic_write_bytes

__all__ = ["PATHS_FIGURE", "clipped_texts", "paths_figure", "write_paths_figure"]

PATHS_FIGURE = "figures/paths.png"
_BLOCKS = ("training", "test")


def _path_xy(path: Path) -> np.ndarray:
    with path.open("rb") as handle:
        messages = make_reader(handle).iter_messages(topics=["/participant/pose"], log_time_order=True)
        poses = [json.loads(m.data)["pose"]["position"] for _, _, m in messages]
    return np.array([[p["x"], p["y"]] for p in poses]).reshape(-1, 2)


def _colour_keys(entries: list[dict[str, Any]]) -> tuple[str, list[str]]:
    tiers = [e["tier"] for e in entries]
    if any(t is not None for t in tiers):
        return "tier", sorted({str(t) for t in tiers}, key=lambda t: (len(t), t))
    return "participant", sorted({e["participant"] for e in entries})


def paths_figure(bundle: Path, manifest: dict[str, Any], metas: list[dict[str, Any]]) -> Figure:
    """The figure (a constrained layout, so no title, label or legend is cut at the canvas edge)."""
    entries = manifest["episodes"]
    by, keys = _colour_keys(entries)
    palette = colormaps["viridis" if by == "tier" else "tab20"].resampled(max(len(keys), 2))
    colour = {k: palette(i) for i, k in enumerate(keys)}
    fig = Figure(figsize=(10, 5.2), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 2, sharex=True, sharey=True)
    for ax, block in zip(axes, _BLOCKS, strict=True):
        chosen = [(e, m) for e, m in zip(entries, metas, strict=True) if e["block_name"] == block]
        for entry, _meta in chosen:
            xy = _path_xy(bundle / entry["path"])
            key = str(entry["tier"]) if by == "tier" else entry["participant"]
            ax.plot(xy[:, 0], xy[:, 1], lw=0.6, alpha=0.5, color=colour[key])
        goals = {tuple(g) for _, m in chosen for g in m["goals"]}
        if goals:
            gx, gy = zip(*sorted(goals), strict=True)
            ax.scatter(gx, gy, marker="*", s=120, color="crimson", zorder=3, label="goals")
        sizes = {(m["room_size"][0], m["room_size"][2]) for _, m in chosen}
        for width, depth in sorted(sizes):
            ax.add_patch(_room(width, depth))
        ax.set_title(f"{block} block: {len(chosen)} episodes")
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
    axes[0].set_ylabel("y (m)")
    if by == "tier":
        for key in keys:
            axes[1].plot([], [], color=colour[key], label=f"tier {key}")
    axes[1].legend(loc="upper right", fontsize=8)
    fig.suptitle("Participant paths in the room frame (coloured by " + by + ")")
    return fig


def clipped_texts(fig: Figure) -> list[str]:
    """The visible texts of ``fig`` (titles, labels, ticks, legend) that reach past its canvas, drawn."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    width, height = fig.canvas.get_width_height()
    texts = [t for t in (getattr(fig, "_suptitle", None), *fig.texts) if t is not None]
    for ax in fig.axes:
        texts += [ax.title, ax.xaxis.label, ax.yaxis.label]
        legend = ax.get_legend()
        texts += list(legend.get_texts()) if legend is not None else []
        for axis, (lo, hi) in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
            low, high = min(lo, hi), max(lo, hi)
            texts += [tick.label1 for tick in axis.get_major_ticks() if low <= tick.get_loc() <= high]
    clipped = []
    for text in texts:
        if not text.get_visible() or not text.get_text():
            continue
        box = text.get_window_extent(renderer)
        if box.x0 < -0.5 or box.y0 < -0.5 or box.x1 > width + 0.5 or box.y1 > height + 0.5:
            clipped.append(text.get_text())
    return clipped


def write_paths_figure(bundle: Path, manifest: dict[str, Any], metas: list[dict[str, Any]]) -> str:
    """Draw the figure into ``bundle/figures/paths.png``; return its relative path."""
    fig = paths_figure(bundle, manifest, metas)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    atomic_write_bytes(bundle / PATHS_FIGURE, buf.getvalue())
    return PATHS_FIGURE


def _room(width: float, depth: float) -> Rectangle:
    return Rectangle((-width / 2, -depth / 2), width, depth, fill=False, lw=1.0, ec="grey", ls="--")
