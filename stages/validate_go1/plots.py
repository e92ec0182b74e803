"""The PNGs of the paths, one figure per scenario group: a panel per scenario with the room, its boxes,
the goal circle (green, dashed edge), the light (a yellow star where it hangs, or its circle, dotted, with a
star where it starts), the start (arrow), every controller's trunk path, every plan of the policy (thin
dotted), a 1 m scale bar, and in the title the scenario, its room and each controller's outcome
(S success, F fall, T timeout); one legend per figure names the colours and the short names."""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any

import matplotlib as mpl

mpl.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.layout_engine import ConstrainedLayoutEngine
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Rectangle

from stages.common.io.atomic import atomic_write_bytes

__all__ = ["COLOURS", "SHORT_NAMES", "paths_figure", "plot_paths"]

COLOURS = {
    "policy": "#d62728",
    "policy+approach": "#e377c2",
    "chase": "#ff7f0e",
    "running_mean": "#1f77b4",
    "circle_fit": "#17becf",
    "oracle": "#2ca02c",
    "random": "#9a9a9a",
    "human": "#000000",
}
_SHORT = {"success": "S", "fall": "F", "timeout": "T"}
SHORT_NAMES = {"policy": "po", "policy+approach": "pa", "chase": "ch", "running_mean": "rm",
               "circle_fit": "cf", "oracle": "or", "random": "ra"}  # fmt: skip


def _room(ax: Any, s: dict[str, Any]) -> None:
    w, h = s["room_size"]
    ax.add_patch(Rectangle((-w / 2, -h / 2), w, h, fill=False, lw=1.5, ec="#444"))
    for o in s.get("obstacles", []):
        (cx, cy), (hx, hy) = o["center"], o["half_size"]
        ax.add_patch(Rectangle((cx - hx, cy - hy), 2 * hx, 2 * hy, color="#8c6d4f"))
    goal, radius = tuple(s["goal"]), s.get("goal_radius", 0.3)
    ax.add_patch(Circle(goal, radius, color="#2ca02c", alpha=0.25, zorder=1))
    ax.add_patch(Circle(goal, radius, fill=False, ec="#1a7a1a", ls="--", lw=1.0, zorder=6))
    star = {"marker": "*", "ms": 9, "color": "#ffbf00", "mec": "k", "mew": 0.5, "zorder": 7, "ls": ""}
    orbit = s.get("light_orbit")
    if orbit:
        ax.add_patch(Circle(goal, orbit["radius_m"], fill=False, ec="#c89600", ls=":", lw=1.0, zorder=6))
        a = orbit.get("phase_rad", 0.0)
        ax.plot(goal[0] + orbit["radius_m"] * math.cos(a), goal[1] + orbit["radius_m"] * math.sin(a), **star)
    else:
        ax.plot(*s["light"][:2], **star)
    x, y, yaw = s["start"]
    ax.arrow(x, y, 0.5 * math.cos(yaw), 0.5 * math.sin(yaw), width=0.08, color="#1f3f9f", zorder=4)


def _panel(ax: Any, record: dict[str, Any]) -> None:
    s = record["scenario"]
    _room(ax, s)
    for k, plan in enumerate(record.get("plans", [])):
        if plan:
            px, py = zip(*plan, strict=True)
            label = _PLANS if k == 0 else None
            ax.plot(px, py, ls=":", lw=0.5, color=COLOURS["policy"], alpha=0.3, label=label)
    human = record.get("human", {}).get("path")
    if human:
        hx, hy = zip(*human, strict=True)
        ax.plot(hx, hy, lw=1.0, ls="--", color=COLOURS["human"], label="human")
    for name in sorted(record["paths"], key=lambda c: -list(COLOURS).index(c) if c in COLOURS else 0):
        path = record["paths"][name]
        if path:
            xs, ys = zip(*path, strict=True)
            ax.plot(xs, ys, lw=1.1, color=COLOURS.get(name, "k"), label=name)
    ranked = sorted(record["results"], key=lambda c: list(COLOURS).index(c) if c in COLOURS else len(COLOURS))
    outcomes = " ".join(
        f"{SHORT_NAMES.get(c, c[:2])}:{_SHORT[record['results'][c]['outcome']]}" for c in ranked
    )
    w, h = s["room_size"]
    ax.set_title(f"{record['name']}  ({fmt_size(w)} x {fmt_size(h)} m)\n{outcomes}", fontsize=10)
    ax.set_xlim(-w / 2 - 0.3, w / 2 + 0.3)
    ax.set_ylim(-h / 2 - 0.75, h / 2 + 0.3)  # room below the floor for the scale bar
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)  # the room's walls are the frame
    x0, y0 = -w / 2, -h / 2 - 0.45  # under the floor, clear of starts in its corners
    ax.plot([x0, x0 + 1.0], [y0, y0], color="k", lw=2.5, solid_capstyle="butt", zorder=8)
    ax.text(x0 + 1.15, y0, "1 m", ha="left", va="center", fontsize=9, zorder=8)


_PLANS = "policy's plans (its cells)"


def _markers(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Legend entries for what the panels draw besides the paths."""
    orbit = any("light_orbit" in r["scenario"] for r in records)
    light = "light (where its circle starts)" if orbit else "light"
    out = {
        "goal": Line2D([], [], marker="o", ms=10, ls="", mfc="#2ca02c80", mec="#1a7a1a"),
        light: Line2D([], [], marker="*", ms=11, ls="", color="#ffbf00", mec="k", mew=0.5),
        "start (arrow: heading)": Line2D([], [], marker=">", ms=8, ls="", color="#1f3f9f"),
    }
    if any(r["scenario"].get("obstacles") for r in records):
        out["box or wall"] = Line2D([], [], marker="s", ms=9, ls="", color="#8c6d4f")
    return out


def fmt_size(v: float) -> str:
    return f"{v:g}"


def plot_paths(path: Path, records: list[dict[str, Any]], title: str = "") -> None:
    """Write the paths figure of ``records`` to ``path`` (PNG, atomically), titled ``title``."""
    fig = paths_figure(records, title)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, metadata={"Software": None})
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())


def paths_figure(records: list[dict[str, Any]], title: str = "") -> Any:
    """The paths figure of ``records`` (module doc), titled ``title``: a legend above the panels."""
    n = max(1, len(records))
    cols = min(4, n)
    rows = math.ceil(n / cols)
    # h_pad 0.1: at the default padding a row of square rooms' titles ran into the legend above them
    layout = ConstrainedLayoutEngine(h_pad=0.1)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.9 * rows + 1.0), squeeze=False, layout=layout)
    for ax in axes.flat[n:]:
        ax.axis("off")
    for ax, record in zip(axes.flat, records, strict=False):
        _panel(ax, record)
    labels: dict[str, Any] = {}
    for ax in axes.flat[:n]:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            labels.setdefault(label, handle)
    order = sorted(labels, key=lambda k: list(COLOURS).index(k) if k in COLOURS else len(COLOURS))
    names = [f"{SHORT_NAMES[k]} = {k}" if k in SHORT_NAMES else k for k in order]
    if records:
        for name, handle in _markers(records).items():
            labels[name] = handle
            order.append(name)
            names.append(name)
    if labels:
        ncol = min(len(labels), max(2, round(cols * 1.4)))  # as many as the panels' width holds
        fig.legend([labels[k] for k in order], names, loc="outside upper center", ncol=ncol,
                   fontsize=10, frameon=False, title=title or None, title_fontsize=13)  # fmt: skip
    elif title:
        fig.suptitle(title, fontsize=13)
    return fig
