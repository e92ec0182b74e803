"""The sweep stage fans out the injected trainer on any executor and writes the same table every time."""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any

import pytest

from stages.common.runner.executor import TaskError
from stages.sweep import SweepConfig, SweepGrid, TrainTask, run
from stages.sweep.config import TierSpec
from stages.sweep.errors import SweepConfigError, SweepRunError
from stages.sweep.table import COLUMNS
from tests.stages.common.runner.ray_fixtures import ray_instance, tiny_dataset, tiny_raw

__all__ = ["ray_instance", "tiny_dataset", "tiny_raw"]  # fixtures, imported for pytest

GRID = SweepGrid(tiers=(None,), seeds=(0, 1, 2), curricula=("best-first", "none"), train=(("epochs", 3),))


def fake_metrics(task: TrainTask) -> dict[str, Any]:
    """Metrics that depend only on the point, like a seeded training run's."""
    p = task.point
    nll = 1.5 + 0.01 * p.seed + (0.1 if p.curriculum == "none" else 0.0)
    return {
        "settings": {"seed": p.seed, "curriculum": p.curriculum, "features": p.features},
        "units": {"nll_per_step": "nats per 0.1 s step"},
        "heldout": {
            "nll_per_step": {"irl": nll, "bc": 1.9, "uniform": 2.1972245773},
            "nll_per_move": {"irl": nll + 1, "bc": 2.5, "uniform": 2.1972245773},
            "success_rate": {"irl": 0.5 + 0.1 * p.seed, "bc": 0.25, "humans": 0.75},
            "evd": {"irl": None},
        },
    }


def fake_train(task: TrainTask) -> dict[str, Any]:
    """Writes the run's metrics.json into its own folder (as the training stage does) and returns them."""
    metrics = fake_metrics(task)
    task.out.mkdir(parents=True, exist_ok=True)
    (task.out / "metrics.json").write_text(json.dumps(metrics, sort_keys=True))
    (task.out / "pid").write_text(str(os.getpid()))
    return metrics


def failing_train(task: TrainTask) -> dict[str, Any]:
    if task.point.seed == 1:
        raise RuntimeError("out of memory")
    return fake_train(task)


def wrong_train(task: TrainTask) -> dict[str, Any]:
    return {**fake_metrics(task), "settings": {"seed": 99, "curriculum": "none", "features": "default"}}


def no_tiers(_dataset: Path, _spec: TierSpec) -> None:
    raise AssertionError("the grid cuts no tiers")


def _outputs(out: Path) -> dict[str, bytes]:
    return {
        name: (out / name).read_bytes() for name in ("table.csv", "table.md", "comparison.png", "index.html")
    }


@pytest.mark.parametrize(("executor", "workers"), [("local", 2), ("serial", 1)])
def test_same_table_on_any_executor(tiny_dataset: Path, tmp_path: Path, executor: str, workers: int) -> None:
    reference = run(
        SweepConfig(tiny_dataset, tmp_path / "ref", GRID, executor="serial", progress=False),
        train=fake_train,
        cut_tiers=no_tiers,
    )
    config = SweepConfig(
        tiny_dataset, tmp_path / "s", GRID, executor=executor, workers=workers, progress=False
    )
    result = run(config, train=fake_train, cut_tiers=no_tiers)
    assert _outputs(config.out) == _outputs(reference.out)
    with (config.out / "table.csv").open() as handle:
        table = list(csv.DictReader(handle))
    assert tuple(table[0]) == COLUMNS
    assert (
        [r["run"] for r in table]
        == [r["run"] for r in result.rows]
        == [f"tiers-data_default_{c}_seed-{s}" for c in ("best-first", "none") for s in (0, 1, 2)]
    )
    assert (table[4]["nll_step_irl"], table[4]["success_irl"], table[4]["evd_irl"]) == ("1.61", "0.6", "")
    assert (config.out / "comparison.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    plan = json.loads((config.out / "sweep.json").read_text())
    assert [r["name"] for r in plan["runs"]] == [r["run"] for r in table]
    pids = {(config.out / "runs" / r["run"] / "pid").read_text() for r in table}
    assert (str(os.getpid()) in pids) == (executor == "serial")  # the pool ran them in other processes


@pytest.mark.parametrize("executor", ["serial", pytest.param("ray", marks=pytest.mark.ray)])
def test_failed_run_is_reported_and_no_table_is_left(
    request: pytest.FixtureRequest, tiny_dataset: Path, tmp_path: Path, executor: str
) -> None:
    if executor == "ray":
        request.getfixturevalue("ray_instance")
    config = SweepConfig(tiny_dataset, tmp_path / "s", GRID, executor=executor, workers=2, progress=False)
    run(config, train=fake_train, cut_tiers=no_tiers)
    assert (config.out / "table.csv").is_file()
    with pytest.raises(TaskError, match=r"task tiers-data_default_best-first_seed-1 failed after 2 tries"):
        run(config, train=failing_train, cut_tiers=no_tiers)
    assert not (config.out / "table.csv").exists()  # the earlier table is gone: it no longer describes SWEEP
    assert (config.out / "sweep.json").is_file()


def test_metrics_of_another_point_are_refused(tiny_dataset: Path, tmp_path: Path) -> None:
    config = SweepConfig(tiny_dataset, tmp_path / "s", GRID, executor="serial", progress=False)
    with pytest.raises(SweepRunError, match=r"not tiers-data_default_best-first_seed-0; delete the folder"):
        run(config, train=wrong_train, cut_tiers=no_tiers)


def test_sweep_inside_the_dataset_is_refused(tiny_dataset: Path) -> None:
    with pytest.raises(SweepConfigError, match="overlap; put the sweep in a folder of its own"):
        SweepConfig(tiny_dataset, tiny_dataset / "sweep", GRID)
