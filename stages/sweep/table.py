"""The sweep's comparison table: one row per run, on the held-out participants' figures.

Columns: the point's axes, then from its ``metrics.json`` (schema ``miracle.metrics``, units there):
``heldout.nll_per_step.{irl,bc,uniform}``, ``heldout.nll_per_move.irl``,
``heldout.success_rate.{irl,bc,humans}`` and ``heldout.evd.irl`` (empty where no truth is known).
Numbers are written with 4 significant digits, so the CSV and markdown are the same bytes for the same
metrics.
"""

from __future__ import annotations

import csv
import io
from typing import Any

from stages.sweep.plan import SweepPoint, tier_tag

__all__ = ["COLUMNS", "METRIC_COLUMNS", "row", "to_csv", "to_markdown"]

#: (column, path into metrics.json)
METRIC_COLUMNS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("nll_step_irl", ("heldout", "nll_per_step", "irl")),
    ("nll_step_bc", ("heldout", "nll_per_step", "bc")),
    ("nll_step_uniform", ("heldout", "nll_per_step", "uniform")),
    ("nll_move_irl", ("heldout", "nll_per_move", "irl")),
    ("success_irl", ("heldout", "success_rate", "irl")),
    ("success_bc", ("heldout", "success_rate", "bc")),
    ("success_humans", ("heldout", "success_rate", "humans")),
    ("evd_irl", ("heldout", "evd", "irl")),
)
COLUMNS = ("run", "tiers", "features", "curriculum", "seed", *(name for name, _ in METRIC_COLUMNS))


def _get(metrics: dict[str, Any], path: tuple[str, ...]) -> float | None:
    value: Any = metrics
    for key in path:
        value = value.get(key) if isinstance(value, dict) else None
    return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else None


def row(point: SweepPoint, metrics: dict[str, Any]) -> dict[str, Any]:
    """The table row of ``point`` from its run's metrics."""
    return {
        "run": point.name,
        "tiers": tier_tag(point.tiers),
        "features": point.features,
        "curriculum": point.curriculum,
        "seed": point.seed,
        **{name: _get(metrics, path) for name, path in METRIC_COLUMNS},
    }


def _text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def to_csv(rows: list[dict[str, Any]]) -> str:
    """The rows as CSV (header ``COLUMNS``, ``\\n`` line ends)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(COLUMNS)
    for r in rows:
        writer.writerow([_text(r[c]) for c in COLUMNS])
    return buffer.getvalue()


def to_markdown(rows: list[dict[str, Any]], title: str) -> str:
    """The rows as a markdown table under ``title``."""
    lines = [f"# {title}", "", "| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(_text(r[c]) or "-" for c in COLUMNS) + " |" for r in rows]
    return "\n".join(lines) + "\n"
