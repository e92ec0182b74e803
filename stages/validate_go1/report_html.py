"""``REPORT/index.html``: the hidden-goal headline first, then every group (success and SPL with intervals,
paired differences against every baseline), human-likeness, one paths figure per group and every scenario.
Numbers are rounded; a missing value is shown as ``-``; no machine path appears."""

from __future__ import annotations

import html
from typing import Any

__all__ = ["fmt", "report_html"]


def fmt(value: Any, digits: int = 2) -> str:
    """A plain rounded number (``-`` for a missing one), an interval as ``lo to hi`` (a hyphen between
    signed bounds would read as ``-0.35--0.01``)."""
    if value is None:
        return "-"
    if isinstance(value, list | tuple):
        return " to ".join(fmt(v, digits) for v in value)
    if isinstance(value, bool) or not isinstance(value, int | float):
        return html.escape(str(value))
    if isinstance(value, int):
        return str(value)
    return f"{value:.{digits}f}"


def _signed(value: float) -> str:
    return f"{value:+.2f}"


def _table(head: list[str], rows: list[list[str]]) -> str:
    h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><tr>{h}</tr>{body}</table>"


_AGG_HEAD = ["controller", "success", "95% CI", "SPL", "95% CI", "falls", "timeouts", "time to goal, s",
             "path, m", "search", "plan", "hand approach"]  # fmt: skip


def _agg_row(name: str, a: dict[str, Any]) -> list[str]:
    return [
        f"<b>{html.escape(name)}</b>",
        f"{a['successes']}/{a['episodes']} ({fmt(a['success_rate'])})",
        fmt(a["success_ci95"]),
        fmt(a["spl"]),
        fmt(a.get("spl_ci95")),
        fmt(a["falls"]),
        fmt(a["timeouts"]),
        fmt(a["time_to_goal_s"], 1),
        fmt(a["path_length_m"], 1),
        fmt(a.get("search_fraction")),
        fmt(a.get("plan_fraction")),
        fmt(a["approach_fraction"]),
    ]


def _paired_table(comparisons: dict[str, Any]) -> str:
    rows = [
        [
            f"policy minus <b>{html.escape(b)}</b>",
            _signed(c["success_difference"]),
            fmt(c["ci95"]),
            _signed(c["spl_difference"]),
            fmt(c["spl_ci95"]),
        ]
        for b, c in comparisons.items()
    ]
    return _table(["paired on the same scenarios", "success", "95% CI", "SPL", "95% CI"], rows)


def _block(policy: dict[str, Any], baselines: dict[str, Any], comparisons: dict[str, Any]) -> str:
    rows = [_agg_row("policy", policy), *(_agg_row(b, a) for b, a in baselines.items())]
    return _table(_AGG_HEAD, rows) + (_paired_table(comparisons) if comparisons else "")


def _groups(summary: dict[str, Any]) -> str:
    out = []
    for g, agg in summary["groups"].items():
        by_group = summary["baselines_by_group"]
        baselines = {b: by_group[b][g] for b in summary["baselines"] if g in by_group[b]}
        figure = f'<p><img src="paths_{html.escape(g)}.png" alt="paths, group {html.escape(g)}"></p>'
        out.append(f"<h3>{html.escape(g)}</h3>{_block(agg, baselines, summary['comparisons'][g])}{figure}")
    return "".join(out)


def _ends(v: dict[str, Any]) -> list[str]:
    """Where the Frechet distance is attained and the end gap (``-`` in reports from before them)."""
    if "frechet_at_end" not in v:
        return ["-", "-"]
    share = f"{v['frechet_at_end']} of {v['episodes']} ({100 * v['frechet_at_end_share']:.0f}%)"
    return [share, f"{fmt(v['end_gap_m'])} ({fmt(v['end_gap_ci95'])})"]


def _likeness(summary: dict[str, Any]) -> str:
    like = summary.get("likeness")
    if not like:
        return "<p>No scenarios from human trials in this run (pass <code>--humans DATASET</code>).</p>"
    rows = [
        [html.escape(c), fmt(v["episodes"]), f"{fmt(v['dtw_m'])} ({fmt(v['dtw_ci95'])})",
         f"{fmt(v['frechet_m'])} ({fmt(v['frechet_ci95'])})", *_ends(v)]
        for c, v in like.items()
    ]  # fmt: skip
    people = summary.get("likeness_people", {}).get("people")
    if people:
        rows.append(["two people, same layout (the ceiling)", fmt(people["episodes"]),
                     f"{fmt(people['dtw_m'])} ({fmt(people['dtw_ci95'])})",
                     f"{fmt(people['frechet_m'])} ({fmt(people['frechet_ci95'])})",
                     *_ends(people)])  # fmt: skip
    n = summary.get("likeness_people", {})
    counts = (
        f"<p>{fmt(n.get('trials'))} trials of {fmt(n.get('participants'))} people, "
        f"{fmt(n.get('layouts'))} layouts.</p>"
    )
    paired = [
        [f"policy minus {html.escape(c)}", fmt(v["trials"]),
         f"{fmt(v['dtw_difference_m'])} ({fmt(v['dtw_ci95'])})",
         f"{fmt(v['frechet_difference_m'])} ({fmt(v['frechet_ci95'])})"]
        for c, v in summary.get("likeness_paired", {}).items()
    ]  # fmt: skip
    head = ["", "trials", "DTW, m (95% CI)", "Frechet, m (95% CI)",
            "Frechet attained at the end (last 10% of the person's path)", "end gap, m (95% CI)"]  # fmt: skip
    table = _table(head, rows)
    if not paired:
        return counts + table
    head = [
        "paired, same trials (negative: the policy is closer)",
        "trials",
        "DTW difference, m",
        "Frechet, m",
    ]
    return counts + table + _table(head, paired)


def _camera(summary: dict[str, Any]) -> str:
    cam = summary.get("camera")
    if not cam:
        return ""
    return (
        f"<h2>Camera sensor</h2><p>{fmt(cam['readings'])} readings: {fmt(cam['ms_per_reading'], 1)} ms each; "
        f"the camera and the geometric sensor agree on whether the light is seen in "
        f"{fmt(cam['detection_agreement'])} of them (both {fmt(cam['both'])}, camera only "
        f"{fmt(cam['camera_only'])}, geometric only {fmt(cam['geometric_only'])}); where both see it, "
        f"bearing error {fmt(cam['bearing_abs_err_deg'], 2)} degrees, range error "
        f"{fmt(cam['range_abs_err_m'])} m.</p>"
    )


def _scenarios(summary: dict[str, Any], recorded: bool) -> str:
    rows = []
    controllers = ["policy", *summary["baselines"]]
    for s in summary["scenarios"]:
        eps = {"policy": s["policy"], **s["baselines"]}
        cells = []
        for c in controllers:
            e = eps.get(c)
            if e is None:  # a baseline not run on this scenario (a human trial; --human-baselines)
                cells.append("not run")
                continue
            link = f' <a href="episodes/{html.escape(s["name"])}__{html.escape(c)}.mcap">mcap</a>'
            cells.append(
                f"{html.escape(e['outcome'])} ({fmt(e['time_to_goal_s'], 1)} s, SPL {fmt(e['spl'])})"
                + (link if recorded else "")
            )
        rows.append([f"<b>{html.escape(s['name'])}</b> ({html.escape(s['group'])})", *cells])
    return _table(["scenario", *controllers], rows)


def _timeouts(settings: dict[str, Any]) -> str:
    """The time limits the run used, as a sentence."""
    text = (
        f"An episode ends after {fmt(settings.get('timeout_s'), 0)} simulated s (a scenario's own limit wins)"
    )
    chance = settings.get("chance_timeout_s")
    if chance is not None:
        text += (
            f"; chase and random stop at {fmt(chance, 0)} s (<code>--chance-timeout</code>: they do not find"
            " a hidden goal and walk to the limit), except on human trials"
        )
    return text + "."


def report_html(summary: dict[str, Any], recorded: bool) -> str:
    """The report page of ``summary`` (links the MCAP files when ``recorded``)."""
    head = summary["headline"]
    model = html.escape(summary["model"]["source"])
    n_hidden = head["policy"]["episodes"]
    headline = (
        _block(head["policy"], head["baselines"], head["comparisons"])
        + '<p><img src="paths.png" alt="paths, the hidden-goal scenarios"></p>'
        if n_hidden
        else '<p>No hidden-goal scenarios in this run.</p><p><img src="paths.png" alt="paths"></p>'
    )
    return f"""<!doctype html>
<html><head><meta charset="utf-8"><title>MIRACLE Go1 validation</title>
<style>body{{font-family:sans-serif;margin:2em;max-width:1500px}}
table{{border-collapse:collapse;margin:0.6em 0}}
td,th{{border:1px solid #ccc;padding:4px 8px;font-size:14px;text-align:left}}img{{max-width:100%}}</style>
</head><body>
<h1>MIRACLE: Unitree Go1 validation</h1>
<p>Policy <code>{summary["policy"]["sha256"][:12]}</code>, Go1 model: {model}. The policy decides where to go
and when to stop; hand-written code searches, routes around walls and boxes, steers and trots. Success = the
robot stops inside the goal circle and stays stopped for 1 s (falls are checked first); SPL = success
&times; shortest free path to the circle / path length. Intervals are bootstrap 95% intervals over
scenarios; differences are paired on the same scenarios. Path shares: searching, along the policy's cells,
and a hand-written walk to a cue point. {_timeouts(summary.get("settings", {}))}</p>
<h2>Headline: the hidden-goal scenarios ({n_hidden})</h2>{headline}
<h2>By scenario group</h2>{_groups(summary)}
<h2>Human-likeness (distance to the person's path in the same trial)</h2>{_likeness(summary)}
{_camera(summary)}
<h2>Scenarios</h2>{_scenarios(summary, recorded)}
</body></html>
"""
