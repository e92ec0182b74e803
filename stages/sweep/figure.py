"""The sweep's PNG: every run's cross-validated figures with their 95% intervals, beside the baselines.

One panel per figure: held-out success, NLL per move and DTW to the human path, each model of a run as a
marker with its interval (IRL filled, the baselines hollow beside it), and two panels of paired
differences on the same episodes: IRL minus BC in NLL per move and IRL minus chase in success (the zero
line marks "no difference"). Runs are along the x axis, labelled by the axes that vary across the sweep;
the sixth panel holds the legend and how to read the bars.
"""

from __future__ import annotations

import io

import matplotlib as mpl

mpl.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.artist import Artist
from matplotlib.axes import Axes

from stages.sweep.table import AXIS_COLUMNS, RunRow

__all__ = ["PANELS", "comparison_png", "run_labels"]

#: (title, section, metric, names drawn)
PANELS: tuple[tuple[str, str, str, tuple[str, ...]], ...] = (
    (
        "success (end within the success radius; higher is better)",
        "model",
        "success",
        ("irl", "bc", "chase", "running_mean", "circle_fit", "oracle_goal", "humans"),
    ),
    ("NLL per move (nats; lower is better)", "model", "nll_per_move", ("irl", "bc", "uniform")),
    (
        "DTW to the human path (m; lower is better)",
        "model",
        "dtw_to_human_m",
        ("irl", "bc", "chase", "circle_fit"),
    ),
    ("IRL - BC, NLL per move (paired; < 0: IRL better)", "paired", "nll_per_move", ("irl-bc",)),
    ("IRL - chase, success (paired; > 0: IRL better)", "paired", "success", ("irl-chase",)),
)
_STYLE = {
    "irl": ("o", "tab:blue"),
    "bc": ("D", "tab:orange"),
    "chase": ("v", "tab:red"),
    "running_mean": ("^", "tab:purple"),
    "circle_fit": ("s", "tab:green"),
    "oracle_goal": ("*", "0.45"),
    "uniform": ("x", "0.3"),
    "humans": ("P", "tab:brown"),
}


def run_labels(rows: list[RunRow]) -> list[str]:
    """Each run's x label: the values of the axes that differ between runs (the run name if none do)."""
    axes = [r.axes() for r in rows]
    varying = [c for c in AXIS_COLUMNS[1:] if len({str(a[c]) for a in axes}) > 1]
    if not varying:
        return [r.run for r in rows]
    return ["\n".join(f"{c} {a[c]}" if c in ("tiers", "seed") else str(a[c]) for c in varying) for a in axes]


def _panel(ax: Axes, rows: list[RunRow], section: str, metric: str, names: tuple[str, ...]) -> None:
    width = 0.8 / len(names)
    for j, name in enumerate(names):
        marker, colour = _STYLE.get(name.split("-")[0] if section == "paired" else name, ("o", "k"))
        xs: list[float] = []
        ys: list[float] = []
        err: list[list[float]] = [[], []]
        for i, r in enumerate(rows):
            fig = r.get(section, name, metric)
            if fig is None or fig.mean is None:
                continue
            xs.append(i + (j - (len(names) - 1) / 2) * width)
            ys.append(fig.mean)
            lo = fig.mean if fig.lo is None else fig.lo
            hi = fig.mean if fig.hi is None else fig.hi
            err[0].append(fig.mean - lo)
            err[1].append(hi - fig.mean)
        if xs:
            filled = name in ("irl", "humans") or section == "paired"
            ax.errorbar(
                xs,
                ys,
                yerr=err,
                fmt=marker,
                color=colour,
                mfc=colour if filled else "none",
                ms=6 if name == "irl" else 5,
                capsize=2,
                lw=1,
                label=name,
            )
    if section == "paired":
        ax.axhline(0.0, color="0.4", lw=0.8, ls="--")
    if metric == "success" and section == "model":
        ax.set_ylim(-0.03, 1.03)


def comparison_png(rows: list[RunRow], title: str) -> bytes:
    """PNG bytes of the panels (see the module docstring)."""
    labels = run_labels(rows)
    width = max(3.6, 0.7 * len(rows) + 1.6)
    fig, axes = plt.subplots(2, 3, figsize=(3 * width, 8.4), squeeze=False)
    flat = list(axes.flat)
    for ax, (label, section, metric, names) in zip(flat, PANELS, strict=False):
        _panel(ax, rows, section, metric, names)
        ax.set_xticks(range(len(rows)), labels, fontsize=7)
        ax.set_xlim(-0.6, len(rows) - 0.4)
        ax.set_title(label, fontsize=9)
    handles: dict[str, Artist] = {}
    for ax in flat[:3]:
        for handle, name in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(name, handle)
    flat[-1].axis("off")
    if handles:
        flat[-1].legend(list(handles.values()), list(handles), fontsize=8, loc="upper left", ncols=2)
    flat[-1].text(
        0.0,
        0.25,
        "Each run: K-fold cross-validation over participants;\n"
        "markers: mean over the held-out episodes,\n"
        "bars: 95% bootstrap interval resampling participants.\n"
        "Baselines and humans on the same episodes.",
        fontsize=8,
        va="center",
    )
    fig.suptitle(title)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()
