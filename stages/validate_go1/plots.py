"""The PNG of the paths: one panel per scenario, the room, goal circle, light, start and each controller's
trunk path, with the policy's planned waypoints."""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any

import matplotlib as mpl

mpl.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Circle, Rectangle

from stages.common.io.atomic import atomic_write_bytes

__all__ = ["COLOURS", "plot_paths"]

COLOURS = {"policy": "#d62728", "straight": "#1f77b4", "random": "#9a9a9a"}


def _panel(ax: Any, record: dict[str, Any]) -> None:
    s = record["scenario"]
    w, h = s["room_size"]
    ax.add_patch(Rectangle((-w / 2, -h / 2), w, h, fill=False, lw=1.5, ec="#444"))
    for o in s.get("obstacles", []):
        (cx, cy), (hx, hy) = o["center"], o["half_size"]
        ax.add_patch(Rectangle((cx - hx, cy - hy), 2 * hx, 2 * hy, color="#8c6d4f"))
    ax.add_patch(Circle(tuple(s["goal"]), s.get("goal_radius", 0.3), color="#2ca02c", alpha=0.5))
    ax.plot(*s["light"][:2], marker="*", ms=11, color="#ffbf00", mec="k", mew=0.5, zorder=5)
    x, y, yaw = s["start"]
    ax.arrow(x, y, 0.5 * math.cos(yaw), 0.5 * math.sin(yaw), width=0.08, color="#1f3f9f", zorder=4)
    for plan in record.get("plans", [])[:1]:
        if plan:
            px, py = zip(*plan, strict=True)
            ax.plot(px, py, ls=":", marker=".", ms=3, color=COLOURS["policy"], alpha=0.6)
    for name, path in record["paths"].items():
        if path:
            xs, ys = zip(*path, strict=True)
            ax.plot(xs, ys, lw=1.2, color=COLOURS.get(name, "k"), label=name)
    outcome = record["results"]["policy"]["outcome"]
    ax.set_title(f"{record['name']}{' (novel)' if s.get('novel') else ''}: {outcome}", fontsize=8)
    ax.set_xlim(-w / 2 - 0.3, w / 2 + 0.3)
    ax.set_ylim(-h / 2 - 0.3, h / 2 + 0.3)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=6)


def plot_paths(path: Path, records: list[dict[str, Any]]) -> None:
    """Write the paths figure to ``path`` (PNG, atomically)."""
    n = max(1, len(records))
    cols = min(6, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols, 2.7 * rows + 0.4), squeeze=False)
    for ax in axes.flat[n:]:
        ax.axis("off")
    for ax, record in zip(axes.flat, records, strict=False):
        _panel(ax, record)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="upper center", ncol=len(labels), fontsize=9, frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.35 / (2.7 * rows + 0.4)))
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, metadata={"Software": None})
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())
