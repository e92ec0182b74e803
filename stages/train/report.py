"""The run's figures (PNG) and ``report.html``: loss per curriculum stage, learned reward maps beside the
true goal, human and policy paths, and the held-out metrics."""

from __future__ import annotations

import html
import io
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib as mpl

mpl.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from stages.common.io.atomic import atomic_write_bytes, atomic_write_text
from stages.common.nav.mdp import Grid
from stages.train.curriculum import OrderResult
from stages.train.demos import Demo
from stages.train.evaluate import EpisodePlans

__all__ = ["write_report"]

FIGURES = ("loss_per_stage.png", "reward_maps.png", "paths.png")


def _png(fig: Any) -> bytes:
    buf = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buf, format="png", dpi=90, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def _loss_figure(main: OrderResult, rows: Sequence[dict[str, Any]]) -> bytes:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, (title, curves) in zip(
        axes,
        [
            ("main order", [(main.stages, "")]),
            ("ablation (equal budget)", [(r["stages"], r["order"]) for r in rows]),
        ],
        strict=True,
    ):
        for stages, label in curves:
            x0 = 0
            for st in stages:
                y = st["train_nll_per_move"]
                name = f"{label} stage {st['stage']} (tiers {st['tiers']})".strip()
                (line,) = ax.plot(range(x0, x0 + len(y)), y, label=name)
                x0 += len(y)
                if "heldout_nll_per_move" in st:
                    ax.plot(x0 - 1, st["heldout_nll_per_move"], "D", color=line.get_color(), ms=5)
        ax.set_xlabel("epoch (stages one after another)")
        ax.set_ylabel("NLL per move (nats): training; held-out after the stage (diamond)")
        ax.set_title(title)
        ax.legend(fontsize=7)
    return _png(fig)


def _extent(grid: Grid) -> list[float]:
    w, h = grid.room_size_xy
    return [-w / 2, w / 2, -h / 2, h / 2]


def _reward_figure(demos: Sequence[Demo], plans: EpisodePlans, grid: Grid, picks: list[int]) -> bytes:
    fig, axes = plt.subplots(len(picks), 2, figsize=(8, 3.6 * len(picks)), squeeze=False)
    centres = grid.centres()
    for row, i in enumerate(picks):
        d = demos[i]
        ax = axes[row][0]
        im = ax.imshow(plans.reward[i], origin="lower", extent=_extent(grid), cmap="viridis")
        fig.colorbar(im, ax=ax, fraction=0.046)
        ax.plot(*d.stimulus_xy, "wo", mfc="none", label="stimulus")
        ax.set_title(f"learned r(s)+e(s): {d.episode_id[-9:]}", fontsize=9)
        truth = np.zeros(grid.n_states)
        if d.goal_xy is not None:
            truth = (grid.chebyshev(np.arange(grid.n_states), grid.state_of(d.goal_xy)) <= 1).astype(float)
            for a in (ax, axes[row][1]):
                a.plot(*d.goal_xy, "rx", ms=9, mew=2, label="true goal")
        axes[row][1].imshow(
            truth.reshape(grid.ny, grid.nx), origin="lower", extent=_extent(grid), cmap="Greys"
        )
        axes[row][1].plot(*centres[d.states[0]], "bs", label="start")
        axes[row][1].set_title(f"true goal ({d.goal_source}), success region", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
    return _png(fig)


def _paths_figure(demos: Sequence[Demo], plans: EpisodePlans, grid: Grid, picks: list[int]) -> bytes:
    cols = min(len(picks), 4)
    rows = int(np.ceil(len(picks) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.6 * rows), squeeze=False)
    for ax, i in zip(axes.ravel(), picks, strict=False):
        d = demos[i]
        ax.plot(d.track_xy[:, 0], d.track_xy[:, 1], color="0.4", lw=1, label="human")
        path = plans.greedy[i]
        ax.plot(path[:, 0], path[:, 1], "o-", color="tab:orange", ms=3, lw=1.5, label="policy (greedy)")
        if d.goal_xy is not None:
            ax.plot(*d.goal_xy, "rx", ms=9, mew=2, label="goal")
        ax.plot(*d.stimulus_xy, "o", mfc="none", color="tab:blue", label="stimulus")
        ext = _extent(grid)
        ax.set_xlim(ext[0], ext[1])
        ax.set_ylim(ext[2], ext[3])
        ax.set_aspect("equal")
        ax.set_title(d.episode_id[-9:], fontsize=9)
    for ax in axes.ravel()[len(picks) :]:
        ax.axis("off")
    axes[0][0].legend(fontsize=7)
    return _png(fig)


def _table(d: dict[str, Any]) -> str:
    cells = "".join(
        f"<tr><th>{html.escape(k)}</th><td><code>{html.escape(json.dumps(v))}</code></td></tr>"
        for k, v in d.items()
    )
    return f"<table>{cells}</table>"


def write_report(
    out: Path,
    *,
    metrics: dict[str, Any],
    main: OrderResult,
    rows: Sequence[dict[str, Any]],
    demos: Sequence[Demo],
    plans: EpisodePlans,
    grid: Grid,
    n_episodes: int,
) -> None:
    """Write ``out/figures/*.png`` and ``out/report.html``."""
    picks = [int(i) for i in np.linspace(0, len(demos) - 1, min(n_episodes, len(demos))).round()]
    figs = out / "figures"
    atomic_write_bytes(figs / FIGURES[0], _loss_figure(main, rows))
    atomic_write_bytes(figs / FIGURES[1], _reward_figure(demos, plans, grid, picks))
    atomic_write_bytes(figs / FIGURES[2], _paths_figure(demos, plans, grid, picks))
    h = metrics["heldout"]
    ablation = "".join(
        f"<tr><td>{html.escape(r['order'])}</td><td>{r['epochs_per_stage']}</td>"
        f"<td>{_f(r['heldout']['nll_per_move']['irl'])}</td><td>{_f(r['heldout']['nll_per_step']['irl'])}</td>"
        f"<td>{_f(r['heldout']['success_rate']['irl'])}</td><td>{_f(r['heldout']['evd']['irl'])}</td></tr>"
        for r in rows
    )
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>MIRACLE training run</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto}}
table{{border-collapse:collapse;margin:1em 0}}img{{max-width:100%}}
td,th{{border:1px solid #ccc;padding:3px 8px;text-align:left;font-size:13px}}</style></head><body>
<h1>MIRACLE: deep maximum causal entropy IRL</h1>
<p>Held-out participants: {len(metrics["dataset"]["heldout_participants"])} ({h["episodes"]} episodes).
Units: {html.escape(json.dumps(metrics["units"]))}</p>
<h2>Held-out figures</h2>{_table(h)}
<h2>Curriculum ablation</h2><table><tr><th>order</th><th>epochs/stage</th><th>NLL/move</th><th>NLL/step</th>
<th>success (greedy)</th><th>EVD</th></tr>{ablation}</table>
<p>{html.escape(metrics["paper_objective_note"])}</p>
<h2>Loss per curriculum stage</h2><img src="figures/{FIGURES[0]}" alt="loss per stage">
<h2>Learned reward beside the true goal</h2><img src="figures/{FIGURES[1]}" alt="reward maps">
<h2>Human and policy paths</h2><img src="figures/{FIGURES[2]}" alt="paths">
</body></html>
"""
    atomic_write_text(out / "report.html", page)


def _f(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"
