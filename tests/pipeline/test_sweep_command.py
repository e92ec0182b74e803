"""``miracle sweep``: grid mistakes fail at once, in one line, before any run starts."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline import cli
from stages.sweep import SweepConfig, parse_grid
from tests.stages.common.runner.ray_fixtures import tiny_dataset, tiny_raw

__all__ = ["tiny_dataset", "tiny_raw"]  # fixtures, imported for pytest


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        ("seeds=x", "grid seeds 'x': give integers, e.g. seeds=0,1,2"),
        (
            "seeds=0;epoch=3",
            "grid setting 'epoch' is not a training setting; use the axes tiers, seeds, curricula, features, "
            "stimulus or one of ablation, augment, baselines, batch_size, bc_epochs, ",
        ),
        ("seeds=0;heldout=1", "grid setting 'heldout' is not a training setting"),
        ("seeds=0;epochs=0", "--epochs 0: must be 1-100000"),
        ("seeds=0;folds=1", "--folds 1: must be 2-100"),
        ("seeds=0;folds=two", "grid settings folds='two': "),
        ("seeds=0;workers=4", "grid settings ['workers'] are set by the sweep"),
    ],
)
def test_bad_grid_fails_before_any_run(
    tiny_dataset: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], grid: str, message: str
) -> None:
    out = tmp_path / "sweep"
    assert cli.main(["sweep", str(tiny_dataset), "--out", str(out), "--grid", grid, "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("miracle sweep: error: ") and message in err and err.count("\n") == 1
    assert not out.exists()


def test_help_names_the_axes(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        cli.main(["sweep", "--help"])
    text = capsys.readouterr().out
    assert all(
        axis in text for axis in ("tiers=", "seeds=", "curricula=", "features=", "stimulus=", "docs/RAY.md")
    )


def test_every_other_training_setting_may_be_shared() -> None:
    from pipeline.sweep import grid_settings  # noqa: PLC0415  (imports torch)

    names = grid_settings()
    assert {"folds", "epochs", "bc_epochs", "success_radius_m", "ablation", "resume"} <= set(names)
    assert not {"dataset", "out", "seed", "curriculum", "features", "stimulus", "executor", "workers"} & set(
        names
    )


def test_make_sweeps_default_grid_is_valid(tiny_dataset: Path, tmp_path: Path) -> None:
    from pipeline.sweep import check_tasks  # noqa: PLC0415  (imports torch)

    makefile = (Path(__file__).parents[2] / "Makefile").read_text()
    (line,) = (x for x in makefile.splitlines() if x.startswith("GRID "))
    grid = parse_grid(line.split("?=", 1)[1].strip())
    assert 1 <= grid.size <= 4  # modest: each run is a whole cross-validated training
    check_tasks(SweepConfig(tiny_dataset, tmp_path / "sweep", grid))  # every run's TrainConfig builds
