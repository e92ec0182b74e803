"""``REPORT/index.html``: the summary as tables (overall, per group and controller, human-likeness, every
scenario) and the paths figure."""

from __future__ import annotations

import html
from typing import Any

__all__ = ["report_html"]

_ROW_KEYS = (
    "success_rate",
    "success_ci95",
    "spl",
    "falls",
    "timeouts",
    "wall_contacts",
    "time_to_goal_s",
    "approach_fraction",
    "real_time_factor",
)


def _cell(value: Any) -> str:
    if isinstance(value, list):
        value = "-".join(f"{v:.2f}" for v in value)
    return f"<td>{html.escape(str(value))}</td>"


def _row(name: str, agg: dict[str, Any]) -> str:
    return f"<tr><th>{html.escape(name)}</th>{''.join(_cell(agg[k]) for k in ('episodes', *_ROW_KEYS))}</tr>"


def _by_group(summary: dict[str, Any]) -> str:
    controllers = ["policy", *summary["baselines"]]
    head = "".join(f"<th>{html.escape(c)}</th>" for c in controllers)
    rows = []
    for g, agg in summary["groups"].items():
        aggs = [agg, *(summary["baselines_by_group"][b][g] for b in summary["baselines"])]
        cells = "".join(
            f"<td>{a['successes']}/{a['episodes']} ({_cell(a['success_ci95'])[4:-5]})</td>" for a in aggs
        )
        rows.append(f"<tr><th>{html.escape(g)}</th>{cells}</tr>")
    return f"<table><tr><th>group</th>{head}</tr>{''.join(rows)}</table>"


def _likeness(summary: dict[str, Any]) -> str:
    like = summary.get("likeness")
    if not like:
        return "<p>No scenarios from human trials in this run (pass <code>--humans DATASET</code>).</p>"
    rows = "".join(
        f"<tr><th>{html.escape(c)}</th><td>{v['episodes']}</td><td>{v['dtw_m']:.2f} "
        f"({v['dtw_ci95'][0]:.2f}-{v['dtw_ci95'][1]:.2f})</td><td>{v['frechet_m']:.2f} "
        f"({v['frechet_ci95'][0]:.2f}-{v['frechet_ci95'][1]:.2f})</td></tr>"
        for c, v in like.items()
    )
    return f"<table><tr><th></th><th>trials</th><th>DTW, m</th><th>Frechet, m</th></tr>{rows}</table>"


def _scenarios(summary: dict[str, Any], recorded: bool) -> str:
    rows = []
    for s in summary["scenarios"]:
        eps = {"policy": s["policy"], **s["baselines"]}
        cells = "".join(
            f"<td>{html.escape(e['outcome'])} ({e['time_to_goal_s'] or '-'} s, SPL {e['spl']})"
            + (f' <a href="episodes/{html.escape(s["name"])}__{c}.mcap">mcap</a>' if recorded else "")
            + "</td>"
            for c, e in eps.items()
        )
        label = f"{s['name']} ({s['group']}{', novel' if s['novel'] else ''})"
        rows.append(f"<tr><th>{html.escape(label)}</th>{cells}</tr>")
    head = "".join(f"<th>{html.escape(c)}</th>" for c in ("policy", *summary["baselines"]))
    return f"<table><tr><th>scenario</th>{head}</tr>{''.join(rows)}</table>"


def report_html(summary: dict[str, Any], recorded: bool) -> str:
    """The report page of ``summary`` (links the MCAP files when ``recorded``)."""
    head = "".join(f"<th>{k}</th>" for k in ("", "episodes", *_ROW_KEYS))
    overall = _row("policy", summary) + "".join(_row(k, v) for k, v in summary["baselines"].items())
    model = html.escape(summary["model"]["note"])
    return f"""<!doctype html>
<html><head><meta charset="utf-8"><title>MIRACLE Go1 validation</title>
<style>body{{font-family:sans-serif;margin:2em;max-width:1600px}}
table{{border-collapse:collapse;margin:1em 0}}
td,th{{border:1px solid #ccc;padding:4px 8px;font-size:13px;text-align:left}}img{{max-width:100%}}</style>
</head><body>
<h1>MIRACLE: Unitree Go1 validation</h1>
<p>Policy <code>{summary["policy"]["sha256"][:16]}</code>; robot: {model}.
Success = the robot stops inside the goal circle and stays stopped for 1 s (falls are checked first);
SPL = success &times; shortest free path to the circle / path length; success intervals are bootstrap 95%
intervals over scenarios.</p>
<h2>Overall</h2><table><tr>{head}</tr>{overall}</table>
<h2>Success by scenario group</h2>{_by_group(summary)}
<h2>Human-likeness (distance to the human's path in the same trial)</h2>{_likeness(summary)}
<h2>Paths</h2><img src="paths.png" alt="trunk paths per scenario">
<h2>Scenarios</h2>{_scenarios(summary, recorded)}
</body></html>
"""
