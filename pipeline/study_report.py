"""``OUT/report.html`` of ``miracle study``: per population the models' figures with intervals, the paired
differences, the spread between CV repeats and the learned reward beside the fly at three moments (the IRL
run's ``figures/reward_moments.png``), plus one PNG of success and strategy success per model."""

from __future__ import annotations

import html
import io
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib as mpl

mpl.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from pipeline.study_summary import METRICS, PAIRS
from stages.common.io.atomic import atomic_write_bytes

__all__ = ["fmt_figure", "summary_png", "write_report"]

_LABEL = {
    "nll_per_move": "NLL per move",
    "success": "success",
    "strategy_success": "strategy success",
    "dtw_to_human_m": "DTW to human (m)",
    "final_distance_m": "final distance (m)",
}
_DIGITS = {"nll_per_move": 3}


def fmt_figure(fig: Mapping[str, Any] | None, metric: str) -> str:
    """``0.86 [0.72, 0.97]`` (NLL with 3 decimals), ``-`` where undefined."""
    if not fig or fig.get("mean") is None:
        return "-"
    d = _DIGITS.get(metric, 2)
    ci = fig.get("ci95")
    text = f"{fig['mean']:.{d}f}"
    return text if not ci else f"{text} [{ci[0]:.{d}f}, {ci[1]:.{d}f}]"


def _table(rows: Mapping[str, Mapping[str, Any]], first: str) -> str:
    head = "".join(f"<th>{_LABEL[m]}</th>" for m in METRICS)
    body = "".join(
        f"<tr><th>{html.escape(name)}</th>"
        + "".join(f"<td>{fmt_figure(figs.get(m), m)}</td>" for m in METRICS)
        + "</tr>"
        for name, figs in rows.items()
    )
    return f"<table><tr><th>{first}</th>{head}</tr>{body}</table>"


def _spread(pop: Mapping[str, Any]) -> str:
    rows = []
    for name, metrics in pop.get("spread_between_repeats", {}).items():
        cells = []
        for m in METRICS:
            row = metrics.get(m)
            d = _DIGITS.get(m, 2)
            cells.append("-" if row is None else f"{row['min']:.{d}f} - {row['max']:.{d}f}")
        rows.append(f"<tr><th>{html.escape(name)}</th>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    head = "".join(f"<th>{_LABEL[m]}</th>" for m in METRICS)
    return f"<table><tr><th>lowest - highest repeat</th>{head}</tr>{''.join(rows)}</table>"


def summary_png(populations: Mapping[str, Any]) -> bytes:
    """Bars of success and strategy success per model and population, with their 95% intervals."""
    names = list(populations)
    fig, axes = plt.subplots(
        len(names), 1, figsize=(9, 2.6 * len(names) + 0.6), squeeze=False, layout="constrained"
    )
    for ax, name in zip(axes[:, 0], names, strict=True):
        models = populations[name]["models"]
        labels = list(models)
        x = np.arange(len(labels))
        for k, (metric, colour) in enumerate((("success", "tab:blue"), ("strategy_success", "tab:orange"))):
            means = [models[m].get(metric, {}).get("mean") for m in labels]
            cis = [models[m].get(metric, {}).get("ci95") for m in labels]
            ok = [i for i, v in enumerate(means) if v is not None]
            if not ok:
                continue
            mean = np.array([means[i] for i in ok])
            err = np.array([[mean[j] - cis[i][0], cis[i][1] - mean[j]] for j, i in enumerate(ok)]).T
            ax.bar(x[ok] + (k - 0.5) * 0.38, mean, 0.38, yerr=err, color=colour, label=_LABEL[metric])
        ax.set_xticks(x, labels, rotation=20, ha="right")
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("share of episodes")
        ax.set_title(f"population {name}: within 0.5 m (95% CI over participants)")
        ax.legend(loc="upper right", fontsize=8)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def _population(name: str, pop: Mapping[str, Any], figures: Path) -> str:
    paired = {k: pop["paired"][k] for k in PAIRS if k in pop["paired"]}
    rule = pop.get("best_rule") or "-"
    moments = figures / f"{name}_reward_moments.png"
    image = (
        f'<img src="figures/{moments.name}" alt="learned reward beside the fly, three moments">'
        if moments.is_file()
        else "<p>(no reward figure)</p>"
    )
    notes = "".join(f"<li>{html.escape(n)}</li>" for n in pop.get("notes", []))
    return f"""<h2>Population {html.escape(name)}</h2>
<p>{pop["participants"]} simulated participants ({pop.get("episodes", "-")} held-out episodes per repeat),
{pop["repeats"]} repeats of {pop["folds"]} folds; no test person's layout is in training. Best fitted rule:
<b>{html.escape(rule)}</b> (chosen on {html.escape(pop.get("best_rule_source") or "-")}).</p>
{_table(pop["models"], "model")}
<h3>Paired differences (same episodes; negative NLL, distance and DTW favour IRL)</h3>
{_table(paired, "paired")}
<h3>Spread between CV repeats (each repeat's figure)</h3>{_spread(pop)}
<h3>The learned reward beside the fly at three moments</h3>{image}
{f"<ul>{notes}</ul>" if notes else ""}"""


def _real(real: Mapping[str, Any]) -> str:
    rows = {f"{m} (trained on {pop})": figs for pop, rec in real.items() for m, figs in rec["models"].items()}
    return (
        "<h2>The real DeFINE participant, scored by the models trained on each population</h2>"
        "<p>Reported, never tuned on.</p>" + _table(rows, "model")
    )


def write_report(out: Path, record: Mapping[str, Any]) -> Path:
    """Write ``out/report.html`` and ``out/figures/summary.png``; return the report's path."""
    figures = out / "figures"
    atomic_write_bytes(figures / "summary.png", summary_png(record["populations"]))
    sections = "".join(_population(n, p, figures) for n, p in record["populations"].items())
    real = _real(record["real"]) if record.get("real") else ""
    notes = "".join(f"<li>{html.escape(n)}</li>" for n in record.get("notes", []))
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>MIRACLE study</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto}}table{{border-collapse:collapse;
margin:0.5em 0}}td,th{{border:1px solid #ccc;padding:3px 7px;text-align:right}}img{{max-width:100%}}</style>
</head><body><h1>MIRACLE study: learned interpretation against rules, on layouts never seen in training</h1>
<ul>{notes}</ul><img src="figures/summary.png" alt="success and strategy success per model">
{sections}{real}</body></html>"""
    path = out / "report.html"
    atomic_write_bytes(path, page.encode("utf-8"))
    return path
