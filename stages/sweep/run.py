"""``run(config, train=..., cut_tiers=...) -> SweepResult``: a grid of training runs on the executor.

1. Under the lock of SWEEP, remove the previous table (a SWEEP with ``table.csv`` is a finished sweep)
   and write ``sweep.json`` (the grid and the planned runs).
2. For each tiers setting of the grid, lay out ``SWEEP/datasets/tiers-<tag>/`` (``datasets``) and have
   ``cut_tiers(folder, spec)`` tier it.
3. ``train(task)`` for every point as one task of the executor (``stages.common.runner.executor.map_ordered``:
   results in grid order whatever the executor and its width; a failed task is retried, then reported
   with its run's name, and the table is not written).
4. Check each run's metrics (schema ``miracle.metrics``, format 2: the cross-validated ``cv`` section)
   belong to its point; write the table, the figure and the page (``report``).

The two callables come from the caller (``pipeline.sweep``), because stages never import each other: this
stage plans, fans out and aggregates; the pipeline hands it the training and tiers stages' entry points.
``train`` must be a module-level function (it is shipped to worker processes or Ray tasks) returning the
run's ``metrics.json`` content.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm.auto import tqdm

from schemas import validate
from schemas.errors import SchemaError
from stages.common.io.atomic import atomic_write_json
from stages.common.io.hashing import sha256_file
from stages.common.io.lock import output_lock
from stages.common.runner.executor import ExecutorSpec, map_ordered
from stages.sweep.config import SweepConfig, TierSpec
from stages.sweep.datasets import link_dataset
from stages.sweep.errors import SweepRunError
from stages.sweep.grid import grid_to_mapping
from stages.sweep.plan import TrainTask, dataset_for, tasks
from stages.sweep.report import OUTPUTS, write_outputs
from stages.sweep.table import RunRow, row, to_markdown

__all__ = ["PLAN_FILE", "SweepResult", "TierFn", "TrainFn", "run"]

PLAN_FILE = "sweep.json"
TrainFn = Callable[[TrainTask], dict[str, Any]]
TierFn = Callable[[Path, TierSpec], None]


@dataclass(frozen=True)
class SweepResult:
    """Where the sweep wrote its outputs, and its table rows."""

    out: Path
    rows: list[RunRow]
    outputs: dict[str, Path]

    def summary(self) -> str:
        """The headline table (mean [95% CI] per run) and where the outputs are."""
        markdown = to_markdown(self.rows, f"sweep: {len(self.rows)} runs")
        table = markdown.split("\n", 2)[2].split("\n\n## ", 1)[0] + "\n"
        written = ", ".join(str(self.outputs[name]) for name in ("table.csv", "comparison.png", "index.html"))
        return f"{table}sweep: wrote {written}"


def _check(task: TrainTask, metrics: dict[str, Any]) -> None:
    where = str(task.out / "metrics.json")
    try:
        validate("miracle.metrics", metrics, where)
    except SchemaError as err:
        raise SweepRunError(f"{err}; is the training stage of this version?") from err
    point = task.point
    want = point.settings()
    got = {k: metrics["settings"].get(k) for k in want}
    if got != want:
        msg = (
            f"{task.out}: metrics are for {'/'.join(want)} {tuple(got.values())}, not {point.name}; "
            "delete the folder and run the sweep again"
        )
        raise SweepRunError(msg)


def run(config: SweepConfig, *, train: TrainFn, cut_tiers: TierFn) -> SweepResult:
    """Run the sweep ``config`` (see the module docstring)."""
    plan = tasks(config)
    with output_lock(config.out):
        for name in OUTPUTS:
            (config.out / name).unlink(missing_ok=True)
        atomic_write_json(
            config.out / PLAN_FILE,
            {
                "format": "miracle.sweep",
                "format_version": 2,
                "dataset_manifest_sha256": sha256_file(config.dataset / "manifest.json"),
                "grid": grid_to_mapping(config.grid),
                "runs": [{"name": t.point.name, **t.point.axes()} for t in plan],
            },
        )
        for tiers in dict.fromkeys(t.point.tiers for t in plan if t.point.tiers is not None):
            cut_tiers(link_dataset(config.dataset, dataset_for(config, tiers)), tiers)
        engine = ExecutorSpec(config.executor, workers=config.workers, retries=config.retries)
        with tqdm(total=len(plan), desc="sweep", unit="run", disable=not config.progress) as bar:
            metrics = map_ordered(train, plan, engine, progress=bar.update, describe=lambda t: t.point.name)
        for task, m in zip(plan, metrics, strict=True):
            _check(task, m)
        rows = [row(t.point, m) for t, m in zip(plan, metrics, strict=True)]
        outputs = write_outputs(config.out, rows, metrics[0].get("units", {}))
    return SweepResult(config.out, rows, outputs)
