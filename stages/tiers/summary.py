"""What the tiers hold: a table per tier and a PNG of the paths per tier (so one sees that they differ)."""

from __future__ import annotations

import io
from collections import Counter
from pathlib import Path
from typing import Any

import matplotlib as mpl

mpl.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from stages.common.io.episode_io import read_episode
from stages.common.io.splits import layout_of

__all__ = ["format_table", "load_episode_summary", "paths_figure", "paths_png", "tier_table"]

_PLOT_EVERY = 5


def load_episode_summary(path: Path) -> dict[str, Any]:
    """The fields the summary needs from one episode (module-level so a process pool can run it)."""
    ep = read_episode(path)
    m = ep.meta
    return {
        "path_length": m.get("path_length_computed"),
        "distance": m.get("distance"),
        "score": m.get("score"),
        "block_name": m.get("block_name"),
        "room_size": m.get("room_size"),
        "goal": m.get("true_goal") or m.get("active_goal"),
        "layout": layout_of(m),  # splits.json's folds keep people sharing a layout together
        "xy": ep.xy[::_PLOT_EVERY].tolist(),
    }


def _mean(values: list[Any]) -> float | None:
    vals = [float(v) for v in values if v is not None]
    return round(float(np.mean(vals)), 4) if vals else None


def tier_table(tiers: list[int], trials: list[int], info: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per tier: episodes, trial range, blocks, mean path length, final distance and score."""
    rows = []
    for tier in sorted(set(tiers)):
        sel = [i for i, t in enumerate(tiers) if t == tier]
        rows.append(
            {
                "tier": tier,
                "episodes": len(sel),
                "trials": [min(trials[i] for i in sel), max(trials[i] for i in sel)],
                "blocks": dict(sorted(Counter(str(info[i]["block_name"]) for i in sel).items())),
                "mean_path_length_m": _mean([info[i]["path_length"] for i in sel]),
                "mean_final_distance_m": _mean([info[i]["distance"] for i in sel]),
                "mean_score": _mean([info[i]["score"] for i in sel]),
            }
        )
    return rows


def format_table(rows: list[dict[str, Any]]) -> str:
    """The table as aligned text (what the CLI prints)."""
    head = (
        f"{'tier':>4} {'episodes':>8} {'trials':>9} {'path m':>8} {'final dist m':>12} {'score':>8}  blocks"
    )
    lines = [head]
    for r in rows:
        blocks = ", ".join(f"{k} {v}" for k, v in r["blocks"].items())
        lo, hi = r["trials"]
        lines.append(
            f"{r['tier']:>4} {r['episodes']:>8} {f'{lo}-{hi}':>9} {_fmt(r['mean_path_length_m']):>8} "
            f"{_fmt(r['mean_final_distance_m']):>12} {_fmt(r['mean_score']):>8}  {blocks}"
        )
    return "\n".join(lines)


def _fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def paths_figure(tiers: list[int], info: list[dict[str, Any]], first: str = "latest trials") -> Figure:
    """One panel per tier with every episode's path (grey) and goals (red). The constrained layout keeps
    every label inside the figure (``tight_layout`` with equal-aspect panels cut the x-axis label off)."""
    levels = sorted(set(tiers))
    fig, axes = plt.subplots(
        1, len(levels), figsize=(max(4 * len(levels), 6), 4.6), squeeze=False, layout="constrained"
    )
    for ax, tier in zip(axes[0], levels, strict=True):
        sel = [i for i, t in enumerate(tiers) if t == tier]
        for i in sel:
            xy = np.asarray(info[i]["xy"])
            ax.plot(xy[:, 0], xy[:, 1], color="0.3", lw=0.5, alpha=0.35)
            if info[i]["goal"] is not None:
                ax.plot(*info[i]["goal"], "r.", ms=4)
        room = info[sel[0]]["room_size"] or [10.0, 4.0, 10.0]
        ax.set_xlim(-room[0] / 2, room[0] / 2)
        ax.set_ylim(-room[2] / 2, room[2] / 2)
        ax.set_aspect("equal")
        ax.set_title(f"tier {tier} ({len(sel)} episodes)")
        ax.set_xlabel("x (m)")
    axes[0][0].set_ylabel("y (m)")
    fig.suptitle(f"Paths per curriculum tier (tier 1 = {first}); red: goals")
    return fig


def paths_png(tiers: list[int], info: list[dict[str, Any]], first: str = "latest trials") -> bytes:
    """PNG bytes of :func:`paths_figure` (``first``: what tier 1 holds, for the title)."""
    fig = paths_figure(tiers, info, first)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()
