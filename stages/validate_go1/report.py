"""The validation report: ``REPORT/summary.json`` (schema ``miracle.go1_summary``), ``REPORT/paths.png``
(the hidden-goal scenarios), ``REPORT/paths_<group>.png`` (one per group) and ``REPORT/index.html``.

Aggregates over a set of episodes: ``success_rate = successes / episodes`` with ``success_ci95``, the
2.5 and 97.5 percentiles of the success rate over ``BOOTSTRAP`` resamples of the scenarios (with
replacement, ``default_rng(0)``); ``spl`` the mean of each episode's SPL with ``spl_ci95`` likewise;
``time_to_goal_s`` the mean over successful episodes (null when none); ``falls``, ``timeouts`` and
``wall_contacts`` summed; ``search_fraction``, ``plan_fraction`` and ``approach_fraction`` the mean shares
of the path walked searching, along the policy's cells and by a hand-written walk to a cue point;
``real_time_factor = sum(sim time) / sum(wall time)``.

The **headline** is the hidden-goal scenarios only (a light circling a goal nothing marks; not the
static-light group, which tests walking, nor the human trials, which are for likeness): the policy's and
every baseline's aggregate there, and the paired differences.

Groups: every scenario ``group`` value, and ``with_push`` / ``with_obstacles`` / ``wide_orbit`` (a light
circle wider than ``WIDE_ORBIT_M``) across groups, for the
policy (``groups``) and for each baseline (``baselines_by_group``). ``comparisons[group][baseline]`` is the
policy's success rate and SPL minus the baseline's on the same scenarios, each with a paired bootstrap 95%
interval (the scenarios resampled together).
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import schemas
from stages.common.io.atomic import atomic_write_json, atomic_write_text
from stages.common.io.hashing import sha256_file
from stages.common.nav.policy import POLICY_FILE, Policy
from stages.validate_go1.camera import camera_summary
from stages.validate_go1.likeness import likeness_summary
from stages.validate_go1.model import RobotModel
from stages.validate_go1.plots import plot_paths
from stages.validate_go1.report_html import report_html

__all__ = ["BOOTSTRAP", "aggregate", "bootstrap_ci", "build_summary", "write_report"]

BOOTSTRAP = 2000


def _mean(values: list[float]) -> float:
    return sum(values) / len(values) if values else 0.0


def bootstrap_ci(values: list[float], n: int = BOOTSTRAP) -> list[float]:
    """The 2.5 and 97.5 percentiles of the mean of ``values`` over ``n`` resamples (``default_rng(0)``)."""
    if not values:
        return [0.0, 0.0]
    v = np.asarray(values, dtype=np.float64)
    idx = np.random.default_rng(0).integers(0, len(v), size=(n, len(v)))
    means = v[idx].mean(axis=1)
    return [round(float(np.percentile(means, 2.5)), 4), round(float(np.percentile(means, 97.5)), 4)]


def aggregate(results: list[dict[str, Any]]) -> dict[str, Any]:
    """Metrics over ``results`` (episode records; see module doc)."""
    wins = [r for r in results if r["outcome"] == "success"]
    sim, wall = sum(r["sim_time_s"] for r in results), sum(r["wall_time_s"] for r in results)
    return {
        "episodes": len(results),
        "successes": len(wins),
        "success_rate": round(len(wins) / len(results), 4) if results else 0.0,
        "success_ci95": bootstrap_ci([float(r["outcome"] == "success") for r in results]),
        "spl": round(_mean([r["spl"] for r in results]), 4),
        "spl_ci95": bootstrap_ci([float(r["spl"]) for r in results]),
        "falls": sum(r["outcome"] == "fall" for r in results),
        "timeouts": sum(r["outcome"] == "timeout" for r in results),
        "wall_contacts": sum(r["wall_contacts"] for r in results),
        "time_to_goal_s": round(_mean([r["time_to_goal_s"] for r in wins]), 3) if wins else None,
        "path_length_m": round(_mean([r["path_length_m"] for r in results]), 3),
        "approach_fraction": round(_mean([r["approach_fraction"] for r in results]), 4),
        "search_fraction": round(_mean([r.get("search_fraction", 0.0) for r in results]), 4),
        "plan_fraction": round(_mean([r.get("plan_fraction", 0.0) for r in results]), 4),
        "sim_time_s": round(sim, 3),
        "wall_time_s": round(wall, 3),
        "real_time_factor": round(sim / wall, 3) if wall > 0 else 0.0,
    }


WIDE_ORBIT_M = 1.0  # a light circle wider than this is "wide" (DeFINE: 0.75 m training, 1.5 m test blocks)

_GROUP_TESTS: dict[str, Callable[[dict[str, Any]], bool]] = {
    "with_push": lambda sc: bool(sc.get("pushes")),
    "with_obstacles": lambda sc: bool(sc.get("obstacles")),
    "wide_orbit": lambda sc: float((sc.get("light_orbit") or {}).get("radius_m", 0.0)) > WIDE_ORBIT_M,
}


def _groups(records: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """Scenario records per group name (module doc), in first-seen order."""
    out: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        out.setdefault(str(r["scenario"].get("group", "novel")), []).append(r)
    for name, test in _GROUP_TESTS.items():
        chosen = [r for r in records if test(r["scenario"])]
        if chosen:
            out[name] = chosen
    return out


def _ran(recs: list[dict[str, Any]], controller: str) -> list[dict[str, Any]]:
    """The records of ``recs`` in which ``controller`` ran (human trials may run only some baselines)."""
    return [r for r in recs if controller in r["results"]]


def _paired(recs: list[dict[str, Any]], baseline: str) -> dict[str, Any]:
    """The policy's success and SPL minus ``baseline``'s on the same scenarios, with paired intervals."""
    recs = _ran(recs, baseline)
    win = [
        float(r["results"]["policy"]["outcome"] == "success")
        - float(r["results"][baseline]["outcome"] == "success")
        for r in recs
    ]
    spl = [float(r["results"]["policy"]["spl"]) - float(r["results"][baseline]["spl"]) for r in recs]
    return {
        "success_difference": round(_mean(win), 4),
        "ci95": bootstrap_ci(win),
        "spl_difference": round(_mean(spl), 4),
        "spl_ci95": bootstrap_ci(spl),
    }


def _comparisons(groups: dict[str, list[dict[str, Any]]], baselines: list[str]) -> dict[str, Any]:
    return {name: {b: _paired(recs, b) for b in baselines if _ran(recs, b)} for name, recs in groups.items()}


def _hidden(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The hidden-goal scenarios (the light circles the goal), not those built from human trials."""
    return [r for r in records if "light_orbit" in r["scenario"] and "human" not in r]


def _headline(records: list[dict[str, Any]], baselines: list[str]) -> dict[str, Any]:
    hidden = _hidden(records)
    return {
        "scenarios": "hidden-goal (the light circles a goal nothing marks), human trials excluded",
        "policy": aggregate([r["results"]["policy"] for r in hidden]),
        "baselines": {b: aggregate([r["results"][b] for r in _ran(hidden, b)]) for b in baselines},
        "comparisons": {b: _paired(hidden, b) for b in baselines},
    }


def _scenario_row(r: dict[str, Any], baselines: list[str]) -> dict[str, Any]:
    sc = r["scenario"]
    return {
        "name": r["name"],
        "group": sc.get("group", "novel"),
        "novel": bool(sc.get("novel", True)),
        "hidden_goal": "light_orbit" in sc,
        "friction_scale": sc.get("friction_scale", 1.0),
        "trunk_mass_delta": sc.get("trunk_mass_delta", 0.0),
        "pushes": len(sc.get("pushes", [])),
        "obstacles": len(sc.get("obstacles", [])),
        "policy": r["results"]["policy"],
        "baselines": {c: r["results"][c] for c in baselines if c in r["results"]},
        **({"likeness": r["likeness"]} if "likeness" in r else {}),
    }


def _no_paths(text: str) -> str:
    """``text`` with every absolute path shortened to its last component (the report names no machine)."""
    return re.sub(r"(?<![\w.])/(?:[^\s/,;:()]+/)+([^\s/,;:()]+)", r"\1", text)


def build_summary(
    records: list[dict[str, Any]], policy: Policy, digest: str, robot: RobotModel, settings: dict[str, Any]
) -> dict[str, Any]:
    """The summary document of a run (validated against ``miracle.go1_summary`` by the writer)."""
    controllers = list(dict.fromkeys(c for r in records for c in r["results"])) or ["policy"]
    baselines = [c for c in controllers if c != "policy"]
    by = {c: [r["results"][c] for r in _ran(records, c)] for c in controllers}
    groups = _groups(records)
    summary = {
        "format_version": 3,
        "headline": _headline(records, baselines),
        **aggregate(by["policy"]),
        "policy": {"sha256": digest, "features": policy.feature_kind},
        "model": {"source": robot.source, "note": _no_paths(robot.note)},
        "settings": settings,
        "groups": {g: aggregate([r["results"]["policy"] for r in recs]) for g, recs in groups.items()},
        "baselines": {c: aggregate(by[c]) for c in baselines},
        "baselines_by_group": {
            c: {
                g: aggregate([r["results"][c] for r in _ran(recs, c)])
                for g, recs in groups.items()
                if _ran(recs, c)
            }
            for c in baselines
        },
        "comparisons": _comparisons(groups, baselines),
        "scenarios": [_scenario_row(r, baselines) for r in records],
    }
    cameras = [e for r in records for e in r.get("camera", {}).values()]
    if cameras:
        summary["camera"] = camera_summary(cameras)
    summary.update(likeness_summary(records, controllers, bootstrap_ci))
    return summary


def write_report(
    out: Path, records: list[dict[str, Any]], policy: Policy, robot: RobotModel, config: Any
) -> dict[str, Any]:
    """Write summary.json, paths.png and index.html under ``out``; return the summary."""
    settings = {
        "seed": config.seed,
        "suite": "file" if config.scenarios else "default",
        "scenarios": len(records),
        "groups": sorted({str(r["scenario"].get("group", "novel")) for r in records}),
        "timeout_s": config.timeout_s,
        **({"chance_timeout_s": chance} if (chance := getattr(config, "chance_timeout_s", None)) else {}),
        "controllers": list(config.controllers),
        "sensor": getattr(config, "sensor", "geometric"),
    }
    summary = build_summary(records, policy, sha256_file(Path(config.policy) / POLICY_FILE), robot, settings)
    schemas.validate("miracle.go1_summary", summary, str(out / "summary.json"))
    atomic_write_json(out / "summary.json", summary)
    groups = _groups(records)
    for name, recs in groups.items():
        plot_paths(out / f"paths_{name}.png", recs, f"group {name}: {len(recs)} scenarios")
    hidden = _hidden(records)
    plot_paths(out / "paths.png", hidden or records, "hidden-goal scenarios" if hidden else "all scenarios")
    atomic_write_text(out / "index.html", report_html(summary, config.record))
    return summary
