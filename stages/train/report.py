"""The run's figures (PNG) and ``report.html``: the models x metrics table with intervals, reward maps at a
few moments of an episode with the cue as the observer saw it, every model's rollout beside the human
path, and the training / validation loss of each curriculum stage."""

from __future__ import annotations

import html
import io
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib as mpl

mpl.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle

from stages.common.io.atomic import atomic_write_bytes, atomic_write_text
from stages.common.nav.mdp import Grid
from stages.train.cv import METRICS
from stages.train.demos import Demo
from stages.train.evaluate import MODELS, EpisodeResult, as_policy
from stages.train.jobs import FoldOutcome, new_model

__all__ = ["FIGURES", "write_report"]

FIGURES = ("loss_per_stage.png", "reward_moments.png", "rollouts.png")
LABELS = {
    "irl": "IRL (learned reward)",
    "bc": "BC (same inputs)",
    "rule_circle_fit": "rule: circle fit so far (fitted)",
    "rule_running_mean": "rule: running mean (fitted)",
    "rule_latest": "rule: latest sighting (fitted)",
    "rule_near": "rule: near side of the circle (fitted)",
    "rule_first": "rule: first sighting (fitted)",
    "rule_oracle_goal": "rule: true goal (oracle, fitted)",
    "uniform": "uniform random",
    "humans": "the humans",
}
_COLOURS = {m: f"C{i}" for i, m in enumerate(MODELS)}


def _png(fig: Any) -> bytes:
    buf = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buf, format="png", dpi=80, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def _extent(grid: Grid) -> list[float]:
    w, h = grid.room_size_xy
    return [-w / 2, w / 2, -h / 2, h / 2]


def _loss_figure(final: FoldOutcome) -> bytes:
    fig, ax = plt.subplots(figsize=(8, 3.6))
    x0 = 0
    for st in final.stages:
        y, v = st["train_nll_per_move"], st.get("validation_nll_per_move", [])
        (line,) = ax.plot(
            range(x0, x0 + len(y)), y, label=f"stage {st['stage']} tiers {st['tiers']} (training)"
        )
        if v:
            ax.plot(range(x0, x0 + len(v)), v, "--", color=line.get_color(), label="validation")
            ax.plot(x0 + st["best_epoch"] - 1, v[st["best_epoch"] - 1], "D", color=line.get_color())
        x0 += len(y)
    ax.set_xlabel("epoch (stages one after another); diamond: the epoch kept")
    ax.set_ylabel("NLL per move (nats)")
    ax.set_title("final model: training and validation loss per curriculum stage")
    ax.legend(fontsize=7)
    return _png(fig)


def _reward_figure(
    demo: Demo, outcome: FoldOutcome, grid: Grid, horizon: int, hidden: tuple[int, ...]
) -> bytes:
    """The learned r + e at three moments of ``demo``, with the fly samples seen (in view) by then."""
    grid = demo.grid or grid
    policy = as_policy(new_model(outcome.spec, outcome.weights, hidden), grid, horizon, outcome.spec)
    last = min(demo.n_moves, horizon - 1)
    steps = sorted({0, last // 2, last})
    times = outcome.spec.step_times(demo.t0, horizon)
    seen_all = demo.seen
    fig, axes = plt.subplots(1, len(steps), figsize=(4 * len(steps), 3.8), squeeze=False)
    for ax, t in zip(axes[0], steps, strict=True):
        wall = float(times[t])
        im = ax.imshow(
            policy.reward_map(grid.room_size_xy, demo.sightings.until(wall), now=wall),  # type: ignore[union-attr]
            origin="lower",
            extent=_extent(grid),
            cmap="viridis",
        )
        fig.colorbar(im, ax=ax, fraction=0.046).set_label("learned r(s) + e(s), nats", fontsize=8)
        ax.set_xlabel("x (m)", fontsize=8)
        ax.set_ylabel("y (m)", fontsize=8)
        seen = seen_all.xy[seen_all.t <= wall]
        ax.plot(seen[:, 0], seen[:, 1], ".", color="w", ms=2, label="fly seen so far (in view)")
        ax.plot(*grid.centres()[demo.states[min(t, len(demo.states) - 1)]], "bs", label="human now")
        if demo.goal_xy is not None:
            ax.plot(*demo.goal_xy, "rx", ms=9, mew=2, label="goal (not given)")
        ax.set_title(f"step {t} ({wall - demo.t0:.1f} s): r(s)+e(s)", fontsize=9)
    axes[0][0].legend(fontsize=6, loc="lower left")
    return _png(fig)


def _rollout_figure(picks: Sequence[tuple[Demo, EpisodeResult]], fallback: Grid) -> bytes:
    fig, axes = plt.subplots(1, len(picks), figsize=(4.2 * len(picks), 4.2), squeeze=False)
    for ax, (d, res) in zip(axes[0], picks, strict=True):
        grid = d.grid or fallback
        centres = grid.centres()
        ax.plot(d.track_xy[:, 0], d.track_xy[:, 1], color="0.3", lw=2, label="human")
        for name, path in res.paths.items():
            xy = centres[path] + (MODELS.index(name) - 4) * 0.02
            ax.plot(xy[:, 0], xy[:, 1], "-", color=_COLOURS[name], lw=1.2, label=LABELS[name])
            ax.plot(*xy[-1], "o", color=_COLOURS[name], ms=4)
        if d.goal_xy is not None:
            ax.add_patch(
                Circle((float(d.goal_xy[0]), float(d.goal_xy[1])), 0.5, fill=False, color="r", ls="--")
            )
        ext = _extent(grid)
        ax.set_xlim(ext[0], ext[1])
        ax.set_ylim(ext[2], ext[3])
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)", fontsize=8)
        ax.set_ylabel("y (m)", fontsize=8)
        ax.set_title(f"{d.episode_id[:6]}..{d.episode_id[-9:]} ({d.block_name} block)", fontsize=9)
    axes[0][0].legend(fontsize=6, loc="lower left")
    return _png(fig)


def _left_out(ex: dict[str, Any]) -> str:
    """``No episode was left out.`` or ``3 episodes were left out: 2 no_cue, 1 too_long.``"""
    count = int(ex["count"])
    if count == 0:
        return "No episode was left out."
    reasons = ", ".join(f"{n} {reason}" for reason, n in sorted(dict(ex["by_reason"]).items()))
    return f"{count} episode{'s were' if count > 1 else ' was'} left out: {reasons}."


def _fmt(fig: dict[str, Any] | None, digits: int = 3) -> str:
    if not fig or fig.get("mean") is None:
        return "-"
    lo, hi = fig["ci95"]
    return f"{fig['mean']:.{digits}f} <small>[{lo:.{digits}f}, {hi:.{digits}f}]</small>"


def _models_table(cv: dict[str, Any]) -> str:
    head = "".join(f"<th>{html.escape(m)}</th>" for m in METRICS)
    rows = "".join(
        f"<tr><th>{html.escape(LABELS[m])}</th>"
        + "".join(f"<td>{_fmt(figs.get(k))}</td>" for k in METRICS)
        + "</tr>"
        for m in MODELS
        if (figs := cv["models"].get(m))
    )
    return f"<table><tr><th>model</th>{head}</tr>{rows}</table>"


def _paired_table(cv: dict[str, Any]) -> str:
    rows = "".join(
        f"<tr><th>{html.escape(k)}</th>" + "".join(f"<td>{_fmt(v.get(m))}</td>" for m in METRICS) + "</tr>"
        for k, v in cv["paired"].items()
    )
    return f"<table><tr><th>difference</th>{''.join(f'<th>{m}</th>' for m in METRICS)}</tr>{rows}</table>"


def _curriculum_table(cv: dict[str, Any]) -> str:
    rows = []
    for order, c in cv["curriculum"].items():
        groups = [("all", c["all"])] + [(f"block {k}", v) for k, v in c["by_block"].items()]
        groups += [(f"tier {k}", v) for k, v in c["by_tier"].items()]
        for name, g in groups:
            rows.append(
                f"<tr><td>{html.escape(order)}</td><td>{html.escape(name)}</td><td>{g['episodes']}</td>"
                f"<td>{_fmt(g.get('success'))}</td><td>{_fmt(g.get('nll_per_move'))}</td></tr>"
            )
    head = "<tr><th>order</th><th>episodes</th><th>n</th><th>IRL success</th><th>IRL NLL/move</th></tr>"
    return f"<table>{head}{''.join(rows)}</table>"


def _picks(
    demos: Sequence[Demo], folds: Sequence[FoldOutcome], n: int
) -> list[tuple[Demo, EpisodeResult, FoldOutcome]]:
    by_id = {d.episode_id: d for d in demos}
    items = [(by_id[r.episode_id], r, o) for o in folds for r in o.results if r.episode_id in by_id]
    items.sort(key=lambda x: x[1].episode_id)
    if not items:
        return []
    idx = np.linspace(0, len(items) - 1, min(n, len(items))).round().astype(int)
    return [items[i] for i in sorted(set(idx.tolist()))]


def write_report(
    out: Path,
    *,
    metrics: dict[str, Any],
    final: FoldOutcome,
    folds: Sequence[FoldOutcome],
    demos: Sequence[Demo],
    grid: Grid,
    n_episodes: int,
    hidden: tuple[int, ...] = (128, 128),
) -> None:
    """Write ``out/figures/*.png`` and ``out/report.html``."""
    cv, figs = metrics["cv"], out / "figures"
    horizon = int(metrics["settings"]["horizon"])
    picks = _picks(demos, folds, n_episodes)
    atomic_write_bytes(figs / FIGURES[0], _loss_figure(final))
    if picks:
        d, _, o = picks[len(picks) // 2]
        atomic_write_bytes(figs / FIGURES[1], _reward_figure(d, o, grid, horizon, hidden))
        atomic_write_bytes(figs / FIGURES[2], _rollout_figure([(d, r) for d, r, _ in picks], grid))
    ex = metrics["dataset"]["excluded"]
    kind = metrics["settings"]["features"]
    given = (
        "given the circle centre (about the goal): the oracle reference, not the hidden-goal task"
        if cv["stimulus"] != "causal"
        else f"the fly as the participant could see it up to each step ({kind} features; in view only)"
    )
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>MIRACLE training run</title>
<style>body{{font-family:sans-serif;max-width:1200px;margin:2em auto}}
table{{border-collapse:collapse;margin:1em 0}}img{{max-width:100%}}small{{color:#666}}
td,th{{border:1px solid #ccc;padding:3px 8px;text-align:left;font-size:13px}}</style></head><body>
<h1>MIRACLE: deep maximum causal entropy IRL, cross-validated over participants</h1>
<p>{cv["folds"]} folds over {cv["participants"]} participants ({cv["episodes"]} held-out episodes, every
participant held out once). The models were given {html.escape(given)}; never the goal. Success: the end
point within {cv["success_radius_m"]} m of the true goal. Each figure: the pooled mean over all folds and
its 95% bootstrap interval resampling participants. Epochs were chosen on validation participants inside
each fold's training set. {html.escape(_left_out(ex))}</p>
<h2>Models x metrics</h2>{_models_table(cv)}
<h2>Paired differences (same episodes)</h2>{_paired_table(cv)}
<h2>Curriculum (IRL), overall, per DeFINE block and per tier</h2>{_curriculum_table(cv)}
<h2>Reward at three moments of one held-out episode, with the fly as seen so far</h2>
<img src="figures/{FIGURES[1]}" alt="reward maps">
<h2>Rollouts of each model beside the human path (dashed circle: the goal's success radius)</h2>
<img src="figures/{FIGURES[2]}" alt="rollouts">
<h2>Loss per curriculum stage</h2><img src="figures/{FIGURES[0]}" alt="loss per stage">
</body></html>
"""
    atomic_write_text(out / "report.html", page)
