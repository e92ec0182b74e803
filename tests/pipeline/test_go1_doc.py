"""``miracle go1-doc``: docs/GO1.md's tables are the reports' summary.json rounded, and drift fails."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from pipeline.cli import main
from pipeline.go1_doc import BLOCKS, markers, render_blocks


def _agg(k: int, n: int, spl: float, **extra: Any) -> dict[str, Any]:
    return {
        "successes": k,
        "episodes": n,
        "success_ci95": [0.25, 0.6667],
        "spl": spl,
        "spl_ci95": [0.2225, 0.5595],
        "falls": 0,
        "timeouts": n - k,
        "wall_contacts": 0,
        "time_to_goal_s": 26.528 if k else None,
        "path_length_m": 9.212,
        "search_fraction": 0.0819,
        "plan_fraction": 0.7943,
        "approach_fraction": 0.0,
        **extra,
    }


def _pair(win: float, spl: float) -> dict[str, Any]:
    return {
        "success_difference": win,
        "ci95": [win - 0.2, win + 0.2],
        "spl_difference": spl,
        "spl_ci95": None,
    }


def _ep(outcome: str, spl: float, dist: float = 0.3) -> dict[str, Any]:
    return {"outcome": outcome, "spl": spl, "final_distance_m": dist}


DEFAULT: dict[str, Any] = {
    "headline": {
        "policy": _agg(11, 24, 0.3885),
        "baselines": {"chase": _agg(0, 24, 0.0)},
        "comparisons": {"chase": _pair(0.4583, 0.3885)},
    },
    "groups": {"hidden_goal": _agg(11, 24, 0.3885), "human": _agg(26, 30, 0.76)},
    "baselines_by_group": {"chase": {"hidden_goal": _agg(0, 24, 0.0)}},  # chase never ran a human trial
    "likeness": {
        "chase": {"dtw_m": 0.8036, "dtw_ci95": [0.6873, 0.9293], "frechet_m": 1.8946, "frechet_ci95": None},
        "policy": {"dtw_m": 0.5837, "dtw_ci95": [0.4616, 0.7274], "frechet_m": 1.4613, "frechet_ci95": None},
    },
    "likeness_paired": {"chase": {"dtw_difference_m": -0.22, "dtw_ci95": [-0.2825, -0.1656]}},
    "likeness_people": {"trials": 30, "participants": 3, "layouts": 3, "with_peer": 0},
}
NEW: dict[str, Any] = {
    "headline": {
        "policy": _agg(1, 2, 0.4),
        "baselines": {"circle_fit": _agg(2, 2, 0.87)},
        "comparisons": {"circle_fit": _pair(-0.5, -0.47)},
    },
    "scenarios": [
        {"name": "pocket", "group": "new_pocket", "policy": _ep("success", 0.8231, 0.4785),
         "baselines": {"circle_fit": _ep("success", 0.86)}},
        {"name": "orbit", "group": "new_orbit", "policy": _ep("timeout", 0.0, 0.65),
         "baselines": {"circle_fit": _ep("fall", 0.0)}},
    ],
}  # fmt: skip
CHASE: dict[str, Any] = {
    "headline": {
        "policy": _agg(1, 2, 0.4),
        "baselines": {"chase": _agg(0, 2, 0.0)},
        "comparisons": {"chase": _pair(0.5, 0.4)},
    },
    "scenarios": [
        {"name": "pocket", "policy": _ep("success", 0.82), "baselines": {"chase": _ep("timeout", 0.0)}}
    ],
}
ZEROS: dict[str, Any] = {"headline": {"policy": _agg(0, 24, 0.0), "baselines": {}, "comparisons": {}}}


def test_the_tables_are_the_summaries_rounded() -> None:
    b = render_blocks({"default": DEFAULT, "zeros": ZEROS, "new": NEW, "new_chase": CHASE})
    assert set(b) == set(BLOCKS)
    assert (
        "| policy | 11/24 (0.25-0.67) | 0.39 (0.22-0.56) | 0 | 13 | 0 | 26.5 | 9.2 | 0.08 / 0.79 / 0.00 |"
        in b["default"]
    )
    assert (
        "| chase | 0/24 (0.25-0.67) | 0.00 (0.22-0.56) | 0 | 24 | 0 | - | 9.2 |" in b["default"]
    )  # no wins: -
    assert "| chase | +0.46 (+0.26 to +0.66) | +0.39 |" in b["default"]  # the paired sign; no SPL interval
    assert "| human | 30 | 26/30, SPL 0.76 | - |" in b["groups"]  # chase never ran there
    assert "| policy | 0/24 (0.25-0.67) | 0.00 (0.22-0.56) | 0 | 24 | 0 | - |" in b["zeros"]
    # new rooms: chase's row, column and pair come from the second report
    assert (
        "| chase | 0/2 (0.25-0.67) |" in b["new"] and "| chase | +0.50 (+0.30 to +0.70) | +0.40 |" in b["new"]
    )
    assert "| circle_fit, over the 1 rooms the policy solves | | -0.04 (-0.04 to -0.04) |" in b["new"]
    assert "| pocket | new_pocket | S 0.82 (0.48 m) | S 0.86 | T |" in b["new_rooms"]
    assert "| orbit | new_orbit | T (0.65 m) | F | - |" in b["new_rooms"]  # chase's report lacks this room
    like = b["likeness"]
    assert like.index("| policy (26/30) | 0.58 (0.46-0.73) | 1.46 | | |") < like.index("| chase |")
    assert "| chase | 0.80 (0.69-0.93) | 1.89 | -0.22 (-0.28 to -0.17) | - |" in like
    assert "30 trials, 3 people, 3 layouts, 0 trials with a peer; the people's spread: not measured" in like


def test_the_new_rooms_own_chase_is_used_without_a_second_report() -> None:
    new = json.loads(json.dumps(NEW))
    new["headline"]["baselines"]["chase"] = _agg(0, 2, 0.0)
    for sc in new["scenarios"]:
        sc["baselines"]["chase"] = _ep("timeout", 0.0)
    b = render_blocks({"default": DEFAULT, "zeros": ZEROS, "new": new})
    assert "| chase | 0/2 (0.25-0.67) |" in b["new"]
    assert "| orbit | new_orbit | T (0.65 m) | F | T |" in b["new_rooms"]


def _doc(tmp_path: Path) -> Path:
    parts = ["# GO1\n\nprose kept\n"]
    for block in BLOCKS:
        begin, end = markers(block)
        parts.append(f"{begin}\nold hand-written 0.86\n{end}\n\ntext after {block}\n")
    doc = tmp_path / "GO1.md"
    doc.write_text("\n".join(parts), encoding="utf-8")
    return doc


def _reports(tmp_path: Path, **reports: dict[str, Any]) -> list[str]:
    args = []
    for name, summary in reports.items():
        (tmp_path / name).mkdir()
        (tmp_path / name / "summary.json").write_text(json.dumps(summary), encoding="utf-8")
        args += ["--report", f"{name}={tmp_path / name}"]
    return args


def test_update_is_idempotent_and_check_fails_on_drift(tmp_path: Path) -> None:
    doc = _doc(tmp_path)
    args = ["go1-doc", "--doc", str(doc), *_reports(tmp_path, default=DEFAULT, zeros=ZEROS, new=NEW)]
    assert main([*args, "--check"]) == 1 and b"0.86" in doc.read_bytes()  # check writes nothing
    assert main(args) == 0
    first = doc.read_text(encoding="utf-8")
    assert "0.86\n" not in first and "prose kept\n" in first and "text after zeros\n" in first
    assert "| policy | 11/24 (0.25-0.67) |" in first and str(tmp_path) not in first  # no machine paths
    assert main(args) == 0 and doc.read_text(encoding="utf-8") == first
    assert main([*args, "--check"]) == 0
    doc.write_text(first.replace("11/24", "12/24"), encoding="utf-8")  # a hand edit inside a table
    assert main([*args, "--check"]) == 1


def test_bad_reports_are_one_line_errors_naming_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    doc = _doc(tmp_path)
    args = ["go1-doc", "--doc", str(doc), *_reports(tmp_path, default=DEFAULT, zeros=ZEROS)]
    (tmp_path / "new").mkdir()
    assert main([*args, "--report", f"new={tmp_path / 'new'}"]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'new' / 'summary.json'}: no such file" in err and err.count("\n") == 1
    (tmp_path / "new" / "summary.json").write_text("{not json", encoding="utf-8")
    assert main([*args, "--report", f"new={tmp_path / 'new'}"]) == 2
    assert "summary.json: not JSON" in capsys.readouterr().err
    assert main(args) == 2 and "needs --report new=DIR" in capsys.readouterr().err
    (tmp_path / "new" / "summary.json").write_text(json.dumps({"headline": {}}), encoding="utf-8")
    assert main([*args, "--report", f"new={tmp_path / 'new'}"]) == 2
    assert f"{tmp_path / 'new' / 'summary.json'}: not the expected layout" in capsys.readouterr().err


def test_the_peoples_spread_is_named_when_measured() -> None:
    default = json.loads(json.dumps(DEFAULT))
    default["likeness_people"].update(with_peer=12, people={"dtw_m": 0.41, "dtw_ci95": [0.3, 0.52]})
    default["likeness_paired"]["people"] = {"dtw_difference_m": 0.17, "dtw_ci95": [0.05, 0.29]}
    like = render_blocks({"default": default, "zeros": ZEROS, "new": NEW})["likeness"]
    assert "12 trials with a peer; the people's own spread DTW 0.41 (0.30-0.52), Fréchet -" in like
    assert "the policy minus it DTW +0.17 (+0.05 to +0.29), Fréchet -." in like


def test_where_the_frechet_distance_is_attained_is_shown_when_measured() -> None:
    default = json.loads(json.dumps(DEFAULT))
    default["likeness"]["policy"].update(
        episodes=30, frechet_at_end=22, frechet_at_end_share=0.7333, end_gap_m=2.2443, end_gap_ci95=[1.9, 2.6]
    )
    default["likeness_people"]["people"] = {"dtw_m": 0.41, "frechet_m": 1.2, "episodes": 12,
                                            "frechet_at_end": 6, "end_gap_m": 0.8}  # fmt: skip
    like = render_blocks({"default": default, "zeros": ZEROS, "new": NEW})["likeness"]
    assert "| Fréchet attained at the end | end gap |" in like
    assert "| policy (26/30) | 0.58 (0.46-0.73) | 1.46 | | | 22 of 30 (73%) | 2.24 (1.90-2.60) |" in like
    assert "| chase | 0.80 (0.69-0.93) | 1.89 | -0.22 (-0.28 to -0.17) | - | - | - |" in like  # an old row
    assert "Fréchet 1.20, attained at the end in 6 of 12 (50%), end gap 0.80." in like
