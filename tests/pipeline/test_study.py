"""The study's summary: every figure of summary.json is derived from the runs' per-episode scores."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.study_config import StudyConfig
from pipeline.study_report import fmt_figure, write_report
from pipeline.study_summary import population_summary, summary_record
from schemas import validate
from schemas.errors import ConfigError
from stages.train.cv import repeats_from_record, scores_record
from stages.train.evaluate import EpisodeResult

PEOPLE = [f"p-{i}" for i in range(6)]


def _repeat(rng: np.random.Generator, irl_success: float) -> list[tuple[EpisodeResult, float]]:
    out = []
    for p in PEOPLE:
        for t in range(4):
            models = {
                "irl": {"success": float(rng.random() < irl_success), "nll": 10.0, "dtw_to_human_m": 0.5},
                "bc": {"success": 0.0, "nll": 12.0, "dtw_to_human_m": 0.7},
                "rule_circle_fit": {"success": 1.0, "nll": 11.0, "dtw_to_human_m": 0.6},
                "uniform": {"success": 0.0, "nll": 5 * np.log(9), "dtw_to_human_m": 2.0},
                "humans": {"success": float(t % 2)},
            }
            res = EpisodeResult(f"{p}_S001_T00{t}", p, "test", "scenario4", 1, True, 5, 9, 4, models=models)
            out.append((res, 0.4))
    return out


def test_every_figure_comes_from_the_scores() -> None:
    rng = np.random.default_rng(0)
    main = [_repeat(rng, 0.5), _repeat(rng, 0.9)]
    circle = [_repeat(rng, 0.2), _repeat(rng, 0.3)]
    # through the scores.json record, as the study reads it
    main = repeats_from_record(scores_record(main))
    pop = population_summary(main, circle, participants=6, folds=3, strategy="centre", rule="rule_circle_fit")
    irl = pop["models"]["irl"]
    per_repeat = [np.mean([r.models["irl"]["success"] for r, _ in rep]) for rep in main]
    assert irl["success"]["mean"] == pytest.approx(np.mean(per_repeat), abs=1e-6)
    assert pop["spread_between_repeats"]["irl"]["success"]["per_repeat"] == pytest.approx(
        per_repeat, abs=1e-6
    )
    assert (
        irl["nll_per_move"]["mean"] == pytest.approx(2.0)
        and pop["models"]["bc"]["nll_per_move"]["mean"] == 2.4
    )
    assert pop["paired"]["irl-bc"]["nll_per_move"]["mean"] == pytest.approx(-0.4)
    assert pop["paired"]["irl-best_rule"]["nll_per_move"]["mean"] == pytest.approx(-0.2)
    circle_success = np.mean([np.mean([r.models["irl"]["success"] for r, _ in rep]) for rep in circle])
    assert pop["models"]["irl_circle"]["success"]["mean"] == pytest.approx(circle_success, abs=1e-6)
    gap = pop["paired"]["irl-irl_circle"]["success"]["mean"]
    assert gap == pytest.approx(irl["success"]["mean"] - circle_success, abs=1e-6)
    assert list(pop["models"])[:3] == ["irl", "irl_circle", "bc"] and pop["best_rule"] == "rule_circle_fit"
    assert pop["layouts_unseen"] is True and pop["repeats"] == 2


def test_without_a_named_rule_the_strongest_rule_is_compared(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    main = [_repeat(rng, 0.5)]
    pop = population_summary(main, None, participants=6, folds=3, strategy="near")
    assert pop["best_rule"] == "rule_circle_fit" and "held-out" in pop["best_rule_source"]
    assert "irl_circle" not in pop["models"] and set(pop["paired"]) == {"irl-bc", "irl-best_rule"}
    record = summary_record({"near": pop}, settings={"repeats": 1})
    validate("miracle.study_summary", record, "summary.json")
    (tmp_path / "figures").mkdir()
    page = write_report(tmp_path, record).read_text()
    assert fmt_figure(pop["models"]["irl"]["nll_per_move"], "nll_per_move") in page
    assert (tmp_path / "figures" / "summary.png").read_bytes()[:4] == b"\x89PNG"


def test_bad_study_settings_are_refused_in_one_line() -> None:
    with pytest.raises(ConfigError, match="--folds 9: must be 2 to --participants"):
        StudyConfig(participants=6, folds=9)
    with pytest.raises(ConfigError, match="repeated"):
        StudyConfig(populations=("centre", "centre"))


@pytest.mark.slow
def test_a_tiny_study_end_to_end_and_its_rerun_skips_what_is_done(tmp_path: Path) -> None:
    from pipeline.study import run_study  # noqa: PLC0415 (torch)

    config = StudyConfig(
        out=tmp_path / "study", populations=("centre",), participants=4, trials=2, repeats=1, folds=2,
        epochs=1, bc_epochs=1, workers=1, progress=False,
    )  # fmt: skip
    result = run_study(config)
    record = result.record
    validate("miracle.study_summary", record, "summary.json")
    pop = record["populations"]["centre"]
    assert pop["repeats"] == 1 and pop["folds"] == 2 and pop["layouts_unseen"] is True
    assert {"irl", "bc", "uniform", "humans"} <= set(pop["models"]) and "irl-bc" in pop["paired"]
    assert "Population centre" in result.report.read_text()
    first = result.summary.read_bytes()
    stamps = {p.name for p in (tmp_path / "study" / "centre" / ".stamps").iterdir()}
    assert {"simulate.json", "ingest.json", "tiers.json", "irl.json"} <= stamps
    mtime = (tmp_path / "study" / "centre" / "dataset" / "manifest.json").stat().st_mtime_ns
    assert run_study(config).summary.read_bytes() == first  # same settings: nothing redone, same bytes
    assert (tmp_path / "study" / "centre" / "dataset" / "manifest.json").stat().st_mtime_ns == mtime
