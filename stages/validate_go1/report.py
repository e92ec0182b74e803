"""The validation report: ``REPORT/summary.json`` (schema ``miracle.go1_summary``), ``REPORT/paths.png``
and ``REPORT/index.html``.

Aggregates over a set of episodes: ``success_rate = successes / episodes``; ``spl`` the mean of each
episode's SPL; ``time_to_goal_s`` the mean over successful episodes (null when none); ``falls``,
``timeouts`` and ``wall_contacts`` summed; ``real_time_factor = sum(sim time) / sum(wall time)``.
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

import schemas
from stages.common.io.atomic import atomic_write_json, atomic_write_text
from stages.common.io.hashing import sha256_file
from stages.common.nav.policy import POLICY_FILE, Policy
from stages.validate_go1.model import RobotModel
from stages.validate_go1.plots import plot_paths

__all__ = ["aggregate", "build_summary", "write_report"]


def _mean(values: list[float]) -> float:
    return sum(values) / len(values) if values else 0.0


def aggregate(results: list[dict[str, Any]]) -> dict[str, Any]:
    """Metrics over ``results`` (episode records; see module doc)."""
    wins = [r for r in results if r["outcome"] == "success"]
    sim, wall = sum(r["sim_time_s"] for r in results), sum(r["wall_time_s"] for r in results)
    return {
        "episodes": len(results),
        "successes": len(wins),
        "success_rate": round(len(wins) / len(results), 4) if results else 0.0,
        "spl": round(_mean([r["spl"] for r in results]), 4),
        "falls": sum(r["outcome"] == "fall" for r in results),
        "timeouts": sum(r["outcome"] == "timeout" for r in results),
        "wall_contacts": sum(r["wall_contacts"] for r in results),
        "time_to_goal_s": round(_mean([r["time_to_goal_s"] for r in wins]), 3) if wins else None,
        "path_length_m": round(_mean([r["path_length_m"] for r in results]), 3),
        "approach_fraction": round(_mean([r["approach_fraction"] for r in results]), 4),
        "sim_time_s": round(sim, 3),
        "wall_time_s": round(wall, 3),
        "real_time_factor": round(sim / wall, 3) if wall > 0 else 0.0,
    }


def build_summary(
    records: list[dict[str, Any]], policy: Policy, digest: str, robot: RobotModel, settings: dict[str, Any]
) -> dict[str, Any]:
    """The summary document of a run (validated against ``miracle.go1_summary`` by the writer)."""
    controllers = list(records[0]["results"]) if records else ["policy"]
    by = {c: [r["results"][c] for r in records] for c in controllers}
    groups = {
        "define_layout": aggregate(
            [r["results"]["policy"] for r in records if not r["scenario"].get("novel")]
        ),
        "novel": aggregate([r["results"]["policy"] for r in records if r["scenario"].get("novel")]),
        "with_push": aggregate([r["results"]["policy"] for r in records if r["scenario"].get("push")]),
    }
    return {
        "format_version": 1,
        **aggregate(by["policy"]),
        "policy": {"sha256": digest, "features": policy.feature_kind},
        "model": {"source": robot.source, "note": robot.note},
        "settings": settings,
        "groups": groups,
        "baselines": {c: aggregate(by[c]) for c in controllers if c != "policy"},
        "scenarios": [
            {
                "name": r["name"],
                "novel": bool(r["scenario"].get("novel", False)),
                "friction_scale": r["scenario"].get("friction_scale", 1.0),
                "trunk_mass_delta": r["scenario"].get("trunk_mass_delta", 0.0),
                "push": r["scenario"].get("push") is not None,
                "policy": r["results"]["policy"],
                "baselines": {c: r["results"][c] for c in controllers if c != "policy"},
            }
            for r in records
        ],
    }


_ROW_KEYS = (
    "success_rate",
    "spl",
    "falls",
    "timeouts",
    "wall_contacts",
    "time_to_goal_s",
    "approach_fraction",
    "real_time_factor",
)


def _row(name: str, agg: dict[str, Any]) -> str:
    cells = "".join(f"<td>{html.escape(str(agg[k]))}</td>" for k in ("episodes", *_ROW_KEYS))
    return f"<tr><th>{html.escape(name)}</th>{cells}</tr>"


def _html(summary: dict[str, Any], recorded: bool) -> str:
    head = "".join(f"<th>{k}</th>" for k in ("", "episodes", *_ROW_KEYS))
    overall = _row("policy", summary) + "".join(_row(k, v) for k, v in summary["baselines"].items())
    groups = "".join(_row(f"policy, {k}", v) for k, v in summary["groups"].items())
    rows = []
    for s in summary["scenarios"]:
        eps = {"policy": s["policy"], **s["baselines"]}
        cells = "".join(
            f"<td>{html.escape(e['outcome'])} ({e['time_to_goal_s'] or '-'} s, SPL {e['spl']})"
            + (f' <a href="episodes/{html.escape(s["name"])}__{c}.mcap">mcap</a>' if recorded else "")
            + "</td>"
            for c, e in eps.items()
        )
        rows.append(f"<tr><th>{html.escape(s['name'])}{' *' if s['novel'] else ''}</th>{cells}</tr>")
    ctrl_head = "".join(f"<th>{c}</th>" for c in ("policy", *summary["baselines"]))
    model = html.escape(summary["model"]["note"])
    return f"""<!doctype html>
<html><head><meta charset="utf-8"><title>MIRACLE Go1 validation</title>
<style>body{{font-family:sans-serif;margin:2em;max-width:1400px}}
table{{border-collapse:collapse;margin:1em 0}}
td,th{{border:1px solid #ccc;padding:4px 8px;font-size:13px;text-align:left}}img{{max-width:100%}}</style>
</head><body>
<h1>MIRACLE: Unitree Go1 validation</h1>
<p>Policy <code>{summary["policy"]["sha256"][:16]}</code>; robot: {model}.
Success = trunk within the goal circle;
SPL = success &times; straight-line distance to the circle / path length.</p>
<h2>Overall</h2><table><tr>{head}</tr>{overall}</table>
<h2>Policy by scenario group</h2><table><tr>{head}</tr>{groups}</table>
<h2>Paths</h2><img src="paths.png" alt="trunk paths per scenario">
<h2>Scenarios</h2><p>* = goal or start absent from DeFINE's layouts (the training data).</p>
<table><tr><th>scenario</th>{ctrl_head}</tr>{"".join(rows)}</table>
</body></html>
"""


def write_report(
    out: Path, records: list[dict[str, Any]], policy: Policy, robot: RobotModel, config: Any
) -> dict[str, Any]:
    """Write summary.json, paths.png and index.html under ``out``; return the summary."""
    settings = {
        "seed": config.seed,
        "suite": "file" if config.scenarios else "default",
        "scenarios": len(records),
        "timeout_s": config.timeout_s,
        "controllers": list(config.controllers),
    }
    summary = build_summary(records, policy, sha256_file(Path(config.policy) / POLICY_FILE), robot, settings)
    schemas.validate("miracle.go1_summary", summary, str(out / "summary.json"))
    atomic_write_json(out / "summary.json", summary)
    plot_paths(out / "paths.png", records)
    atomic_write_text(out / "index.html", _html(summary, config.record))
    return summary
