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
from stages.sweep.table import CSV_COLUMNS
from tests.stages.common.runner.ray_fixtures import ray_instance, tiny_dataset, tiny_raw
from tests.stages.sweep.fake_metrics import fake_metrics

__all__ = ["ray_instance", "tiny_dataset", "tiny_raw"]  # fixtures, imported for pytest

GRID = SweepGrid(tiers=(None,), seeds=(0, 1, 2), curricula=("best-first", "none"), train=(("epochs", 3),))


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
    metrics = fake_metrics(task)
    return {**metrics, "settings": {**metrics["settings"], "seed": 99, "curriculum": "none"}}


def old_format_train(task: TrainTask) -> dict[str, Any]:
    """Metrics format 1 (no ``cv``): a run folder left by an older training stage."""
    metrics = fake_metrics(task)
    del metrics["cv"]
    return {**metrics, "format_version": 1}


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
    assert tuple(table[0]) == CSV_COLUMNS
    runs = [f"tiers-data_sightings_causal_{c}_seed-{s}" for c in ("best-first", "none") for s in (0, 1, 2)]
    assert list(dict.fromkeys(r["run"] for r in table)) == [r.run for r in result.rows] == runs
    by_key = {(r["run"], r["section"], r["name"], r["metric"]): r for r in table}
    irl = by_key[runs[4], "model", "irl", "success"]  # none, seed 1
    assert (irl["mean"], irl["ci95_lo"], irl["ci95_hi"], irl["folds"], irl["participants"]) == (
        "0.6",
        "0.5",
        "0.7",
        "2",
        "4",
    )
    assert by_key[runs[4], "model", "irl", "nll_per_move"]["mean"] == "1.61"
    assert by_key[runs[0], "paired", "irl-bc", "nll_per_move"]["mean"] == "-0.6"
    assert by_key[runs[0], "model", "uniform", "nll_per_move"]["ci95_lo"] == ""  # no interval: empty
    assert by_key[runs[3], "curriculum", "none/block:testing", "episodes"]["mean"] == "8"
    assert (runs[0], "model", "oracle_goal", "success") not in by_key  # a model the run did not report
    markdown = (config.out / "table.md").read_text()
    assert "| 0.600 [0.500, 0.700] |" in markdown.splitlines()[8]  # the headline's fifth run, IRL's success
    assert result.summary().count("\n| tiers-data") == 6 and "## " not in result.summary()
    page = (config.out / "index.html").read_text()
    assert (
        f'<a href="runs/{runs[4]}/report.html">' in page and "0.600<br><small>[0.500, 0.700]</small>" in page
    )
    assert (config.out / "comparison.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    plan = json.loads((config.out / "sweep.json").read_text())
    assert [r["name"] for r in plan["runs"]] == runs
    assert plan["runs"][4] == {**plan["runs"][4], "stimulus": "causal", "curriculum": "none", "seed": 1}
    pids = {(config.out / "runs" / run / "pid").read_text() for run in runs}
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
    with pytest.raises(
        TaskError, match=r"task tiers-data_sightings_causal_best-first_seed-1 failed after 2 tries"
    ):
        run(config, train=failing_train, cut_tiers=no_tiers)
    assert not (config.out / "table.csv").exists()  # the earlier table is gone: it no longer describes SWEEP
    assert (config.out / "sweep.json").is_file()


def test_metrics_of_another_point_are_refused(tiny_dataset: Path, tmp_path: Path) -> None:
    config = SweepConfig(tiny_dataset, tmp_path / "s", GRID, executor="serial", progress=False)
    with pytest.raises(
        SweepRunError,
        match=r"seed/curriculum/features/stimulus \(99, 'none', 'sightings', 'causal'\), "
        r"not tiers-data_sightings_causal_best-first_seed-0; delete the folder",
    ):
        run(config, train=wrong_train, cut_tiers=no_tiers)
    assert not (config.out / "table.csv").exists()


def test_metrics_without_cross_validation_are_refused(tiny_dataset: Path, tmp_path: Path) -> None:
    config = SweepConfig(tiny_dataset, tmp_path / "s", GRID, executor="serial", progress=False)
    with pytest.raises(SweepRunError, match=r"seed-0/metrics.json: does not match schema 'miracle.metrics'"):
        run(config, train=old_format_train, cut_tiers=no_tiers)
    assert not (config.out / "table.csv").exists()


def test_sweep_inside_the_dataset_is_refused(tiny_dataset: Path) -> None:
    with pytest.raises(SweepConfigError, match="overlap; put the sweep in a folder of its own"):
        SweepConfig(tiny_dataset, tiny_dataset / "sweep", GRID)
