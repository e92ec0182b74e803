"""The sweep's tables: every run's cross-validated figures, read from its ``metrics.json`` ``cv`` section.

Each run of a sweep is one K-fold cross-validation over participants (schema ``miracle.metrics``, format 2):
``cv.models.<model>.<metric>`` is a mean over the folds' held-out episodes with a 95% bootstrap interval
that resamples participants, ``cv.paired.<a>-<b>.<metric>`` the paired difference on the same episodes
(``irl-bc``, ``irl-chase``, ...; ``<order>-none`` when the run trained every curriculum order), and
``cv.curriculum.<order>`` IRL per DeFINE block and per tier. :func:`row` turns that into a
:class:`RunRow`; the writers make

- ``table.csv``: one line per (run, figure), every figure of every run (:data:`CSV_COLUMNS`: the run's
  axes, its folds / participants / episodes, then ``section`` = model | paired | curriculum, ``name``,
  ``metric``, ``mean``, ``ci95_lo``, ``ci95_hi``);
- the headline (:data:`HEADLINE`): one line per run, IRL beside the baselines and the paired differences,
  each as ``mean [lo, hi]``; and per run a models x metrics table.

Numbers are written with 4 significant digits in the CSV and 3 decimals in the headline, so the outputs
are the same bytes for the same metrics.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from schemas import load_schema
from stages.sweep.config import CURRICULA
from stages.sweep.plan import SweepPoint, tier_tag

__all__ = [
    "AXIS_COLUMNS",
    "CSV_COLUMNS",
    "HEADLINE",
    "METRICS",
    "MODELS",
    "Figure",
    "RunRow",
    "cell",
    "headline_cells",
    "model_table",
    "row",
    "to_csv",
    "to_markdown",
]

_SCHEMA = load_schema("miracle.metrics")
#: Figures a model can report, in the contract's order.
METRICS: tuple[str, ...] = tuple(_SCHEMA["$defs"]["figures"]["propertyNames"]["enum"])
#: Models of the comparison, in the contract's order (IRL first, then the baselines, then the humans).
#: (The schema names the models by a pattern since the fitted rules, rule_<name>; this is its list: the
#: current models of stages.train.evaluate.MODELS, then the hand walks of metrics written before them.)
MODELS: tuple[str, ...] = (
    "irl",
    "bc",
    *(f"rule_{r}" for r in ("circle_fit", "running_mean", "latest", "near", "first", "oracle_goal")),
    "chase",
    "running_mean",
    "circle_fit",
    "oracle_goal",
    "uniform",
    "humans",
)
AXIS_COLUMNS = ("run", "tiers", "features", "stimulus", "curriculum", "seed")
CSV_COLUMNS = (
    *AXIS_COLUMNS,
    "folds",
    "participants",
    "episodes",
    "section",
    "name",
    "metric",
    "mean",
    "ci95_lo",
    "ci95_hi",
)
#: (column label, section, name, metric) of the one-line-per-run table.
HEADLINE: tuple[tuple[str, str, str, str], ...] = (
    *((f"success {m}", "model", m, "success") for m in ("irl", "bc", "chase", "circle_fit", "humans")),
    *((f"NLL/move {m}", "model", m, "nll_per_move") for m in ("irl", "bc", "uniform")),
    *((f"DTW {m}", "model", m, "dtw_to_human_m") for m in ("irl", "bc")),
    ("irl-bc NLL/move", "paired", "irl-bc", "nll_per_move"),
    ("irl-bc DTW", "paired", "irl-bc", "dtw_to_human_m"),
    ("irl-chase success", "paired", "irl-chase", "success"),
)


@dataclass(frozen=True)
class Figure:
    """A mean and its 95% interval (either may be missing: ``None``)."""

    mean: float | None
    lo: float | None = None
    hi: float | None = None


@dataclass(frozen=True)
class RunRow:
    """One run of the sweep: its point, the size of its cross-validation and every figure it reports.

    ``figures`` maps ``(section, name, metric)`` to a :class:`Figure`, in the order of the CSV."""

    point: SweepPoint
    folds: int
    participants: int
    episodes: int
    figures: dict[tuple[str, str, str], Figure]

    @property
    def run(self) -> str:
        return self.point.name

    def axes(self) -> dict[str, Any]:
        p = self.point
        return {
            "run": p.name,
            "tiers": tier_tag(p.tiers),
            "features": p.features,
            "stimulus": p.stimulus,
            "curriculum": p.curriculum,
            "seed": p.seed,
        }

    def get(self, section: str, name: str, metric: str) -> Figure | None:
        return self.figures.get((section, name, metric))


def _num(value: Any) -> float | None:
    return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else None


def _figure(doc: Any) -> Figure | None:
    if not isinstance(doc, dict):
        return None
    ci = doc.get("ci95")
    lo, hi = (_num(ci[0]), _num(ci[1])) if isinstance(ci, list) and len(ci) == 2 else (None, None)
    return Figure(_num(doc.get("mean")), lo, hi)


def _section(doc: Any, names: list[str]) -> Iterator[tuple[str, str, Figure]]:
    """(name, metric, figure) of a ``{name: {metric: figure}}`` block, in ``names`` x METRICS order."""
    for name in names:
        block = doc.get(name) if isinstance(doc, dict) else None
        for metric in METRICS:
            fig = _figure(block.get(metric)) if isinstance(block, dict) else None
            if fig is not None:
                yield name, metric, fig


def _curriculum(doc: Any) -> Iterator[tuple[str, str, Figure]]:
    """IRL per order: ``<order>/all``, ``<order>/block:<b>``, ``<order>/tier:<t>``, with episode counts."""
    if not isinstance(doc, dict):
        return
    for order in (o for o in CURRICULA if isinstance(doc.get(o), dict)):
        groups = {"all": doc[order].get("all")}
        for kind, key in (("block", "by_block"), ("tier", "by_tier")):
            sub = doc[order].get(key)
            groups |= {f"{kind}:{k}": v for k, v in sorted(sub.items())} if isinstance(sub, dict) else {}
        for label, group in groups.items():
            if not isinstance(group, dict):
                continue
            yield f"{order}/{label}", "episodes", Figure(_num(group.get("episodes")))
            for metric in ("success", "nll_per_move"):
                fig = _figure(group.get(metric))
                if fig is not None:
                    yield f"{order}/{label}", metric, fig


def _int(value: Any) -> int:
    return value if isinstance(value, int) and not isinstance(value, bool) else 0


def row(point: SweepPoint, metrics: dict[str, Any]) -> RunRow:
    """The :class:`RunRow` of ``point`` from its run's metrics (format 2; see the module docstring)."""
    cv = metrics.get("cv", {})
    models, paired = cv.get("models", {}), cv.get("paired", {})
    figures: dict[tuple[str, str, str], Figure] = {}
    for name, metric, fig in _section(models, [m for m in MODELS if m in models]):
        figures["model", name, metric] = fig
    for name, metric, fig in _section(paired, sorted(paired)):
        figures["paired", name, metric] = fig
    for name, metric, fig in _curriculum(cv.get("curriculum")):
        figures["curriculum", name, metric] = fig
    return RunRow(
        point=point,
        folds=_int(cv.get("folds")),
        participants=_int(cv.get("participants")),
        episodes=_int(cv.get("episodes")),
        figures=figures,
    )


def _text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def to_csv(rows: list[RunRow]) -> str:
    """Every figure of every run as CSV (header :data:`CSV_COLUMNS`, ``\\n`` line ends)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for r in rows:
        head = [*r.axes().values(), r.folds, r.participants, r.episodes]
        for (section, name, metric), fig in r.figures.items():
            writer.writerow([_text(v) for v in (*head, section, name, metric, fig.mean, fig.lo, fig.hi)])
    return buffer.getvalue()


def cell(fig: Figure | None) -> str:
    """``0.562 [0.375, 0.750]``, the mean alone where there is no interval, ``-`` where there is nothing."""
    if fig is None or fig.mean is None:
        return "-"
    if fig.lo is None or fig.hi is None:
        return f"{fig.mean:.3f}"
    return f"{fig.mean:.3f} [{fig.lo:.3f}, {fig.hi:.3f}]"


def headline_cells(r: RunRow) -> list[str]:
    """The run's cells of :data:`HEADLINE`."""
    return [cell(r.get(section, name, metric)) for _, section, name, metric in HEADLINE]


def model_table(r: RunRow) -> tuple[list[str], list[list[str]]]:
    """The run's models and paired differences x :data:`METRICS`: (header, rows) of cells."""
    header = ["", *METRICS]
    lines = []
    for section in ("model", "paired"):
        names = list(dict.fromkeys(n for s, n, _ in r.figures if s == section))
        lines += [[name, *(cell(r.get(section, name, m)) for m in METRICS)] for name in names]
    return header, lines


def _md(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def to_markdown(rows: list[RunRow], title: str) -> str:
    """The headline table under ``title``, then each run's models x metrics table."""
    header = ["run", *(label for label, *_ in HEADLINE)]
    lines = [f"# {title}", "", _md(header), "|" + "---|" * len(header)]
    lines += [_md([r.run, *headline_cells(r)]) for r in rows]
    for r in rows:
        head, body = model_table(r)
        lines += [
            "",
            f"## {r.run}",
            "",
            f"{r.folds} folds over {r.participants} participants, {r.episodes} held-out episodes; "
            "mean [95% CI resampling participants].",
            "",
            _md(head),
            "|" + "---|" * len(head),
            *(_md(b) for b in body),
        ]
    return "\n".join(lines) + "\n"
