"""The per-block comparison with the real sample reads DeFINE's files as written and prints what they hold."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from stages.simulate import SimulateResult
from stages.simulate.compare import block_table, comparison_png, main, read_study


def test_reads_the_real_sample_per_block(define_sample: Path) -> None:
    trials = read_study(define_sample)
    assert [t.block for t in trials] == ["training"] * 5 + ["test"] * 5
    test = [t for t in trials if t.block == "test"]
    assert all(2.7 < t.distance < 3.0 for t in test)  # the participant's five test trials all end ~2.9 m away
    # the formula used for every study reproduces the sample's own scores (to the printed time's precision)
    assert [t.score for t in trials[:2]] == pytest.approx([894.621985882466, 923.472554342295], rel=1e-7)
    assert trials[0].time == pytest.approx(5.580322) and trials[0].path == pytest.approx(7.478509)
    assert 0.28 < trials[0].still < 0.30  # 184 of 631 steps slower than 0.05 m/s


def test_table_and_figure(define_sample: Path, small_release: SimulateResult) -> None:
    real, simulated = read_study(define_sample), read_study(small_release.out)
    assert len(simulated) == small_release.trials and {t.block for t in simulated} == {"training", "test"}
    table = block_table(real, simulated)
    rows = [line for line in table.splitlines() if line.startswith(("| training", "| test"))]
    assert len(rows) == 10 and "| test | final distance to goal (m) | 2.96 (2.76-2.99) |" in table
    png = comparison_png(real, simulated)
    assert png.startswith(b"\x89PNG") and png == comparison_png(real, simulated)
    assert np.isfinite([t.still for t in simulated]).all()


def test_command_refuses_a_missing_sample(tmp_path: Path) -> None:
    with pytest.raises(SystemExit):
        main(["--sample", str(tmp_path / "nowhere")])
