"""The sweep's PNG: each configuration's held-out NLL per step and success rate, every seed a dot.

A configuration is a (tiers, features, curriculum) triple; its seeds are drawn as dots with their mean
as a bar (IRL), beside the behaviour-cloning baseline (hollow diamonds, mean over seeds) and, for NLL,
the uniform policy (dashed). Lower NLL and higher success are better.
"""

from __future__ import annotations

import io
from typing import Any

import matplotlib as mpl

mpl.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

__all__ = ["comparison_png", "configurations"]

PANELS = (
    (
        "held-out NLL per 0.1 s step (nats, lower is better)",
        "nll_step_irl",
        "nll_step_bc",
        "nll_step_uniform",
    ),
    (
        "held-out rollout success rate (greedy, higher is better)",
        "success_irl",
        "success_bc",
        "success_humans",
    ),
)


def configurations(rows: list[dict[str, Any]]) -> list[tuple[str, list[dict[str, Any]]]]:
    """Rows grouped by (tiers, features, curriculum), in first-seen order, labelled for the x axis."""
    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["tiers"], r["features"], r["curriculum"]), []).append(r)
    return [(f"tiers {t}\n{f}\n{c}", g) for (t, f, c), g in groups.items()]


def _values(group: list[dict[str, Any]], column: str) -> np.ndarray:
    return np.array([r[column] for r in group if r[column] is not None], dtype=float)


def comparison_png(rows: list[dict[str, Any]], title: str) -> bytes:
    """PNG bytes of the two panels (see the module docstring)."""
    configs = configurations(rows)
    x = np.arange(len(configs))
    fig, axes = plt.subplots(1, 2, figsize=(max(8.0, 2.2 * len(configs) + 3), 4.6), squeeze=False)
    for ax, (label, irl, bc, ref) in zip(axes[0], PANELS, strict=True):
        for i, (_, group) in enumerate(configs):
            ours = _values(group, irl)
            if ours.size:
                ax.bar(
                    i,
                    ours.mean(),
                    width=0.6,
                    color="tab:blue",
                    alpha=0.35,
                    label="IRL (mean)" if i == 0 else None,
                )
                ax.plot(
                    np.full(ours.size, i),
                    ours,
                    "o",
                    color="tab:blue",
                    ms=5,
                    label="IRL (seed)" if i == 0 else None,
                )
            base = _values(group, bc)
            if base.size:
                ax.plot(
                    i + 0.22, base.mean(), "D", mfc="none", color="tab:orange", label="BC" if i == 0 else None
                )
            other = _values(group, ref)
            if other.size:
                ax.plot(
                    [i - 0.35, i + 0.35],
                    [other.mean()] * 2,
                    "--",
                    color="0.3",
                    label=("uniform" if ref.endswith("uniform") else "humans") if i == 0 else None,
                )
        if irl.startswith("success"):
            ax.set_ylim(0, 1.05)
        ax.set_xticks(x, [c for c, _ in configs], fontsize=8)
        ax.set_title(label, fontsize=10)
        ax.legend(fontsize=8, loc="best")
    fig.suptitle(title)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()
