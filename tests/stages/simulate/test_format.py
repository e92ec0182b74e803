"""The simulated sessions are written exactly like DeFINE writes them (checked against the real sample)."""

from __future__ import annotations

import csv
import datetime as dt
import itertools
import json
import math
import re
from pathlib import Path

import pytest

from stages.common.define.format import (
    LEGACY_RESULT_COLUMNS,
    RELEASE_RESULT_COLUMNS,
    format_double,
    format_pos,
    format_single,
    minijson,
)
from stages.simulate import SimulateResult
from tests.stages.simulate.helpers import SAMPLE_SESSION, movement, results, sessions

NUMBER_4 = re.compile(r"^-?\d+(\.\d{0,3}[1-9])?$")  # "0.####": at most 4 decimals, no trailing zeros


@pytest.fixture
def sample(define_sample: Path) -> Path:
    return define_sample / SAMPLE_SESSION


def test_minijson_reproduces_the_sample_json_byte_for_byte(sample: Path) -> None:
    for path in sorted(sample.glob("*.json")):
        text = path.read_text()
        assert minijson(json.loads(text)) == text, path.name


def test_number_formats_reproduce_the_sample(sample: Path) -> None:
    for path in sorted(sample.glob("player_movement_T*.csv")):
        with path.open(newline="") as handle:
            for row in csv.DictReader(handle):
                assert format_single(float(row["time"])) == row["time"]
                for col in ("pos_x", "pos_z", "rot_y"):
                    assert format_pos(float(row[col])) == row[col]
    for row in results(sample):
        for col in ("start_time", "end_time", "time", "path_length"):
            assert format_single(float(row[col])) == row[col]
        for col in ("distance", "score"):
            assert format_double(float(row[col])) == row[col]


def test_legacy_layout_files_and_headers_match_the_sample(small_legacy: SimulateResult, sample: Path) -> None:
    expected = {p.name for p in sample.iterdir() if not p.name.startswith("player_movement")}
    sample_header = (sample / "trial_results.csv").read_text().splitlines()[0]
    assert sample_header == LEGACY_RESULT_COLUMNS
    for session in sessions(small_legacy.out):
        names = {p.name for p in session.iterdir()}
        assert {n for n in names if not n.startswith("player_movement")} == expected
        assert (session / "trial_results.csv").read_text().splitlines()[0] == sample_header
        assert movement(session, 1)[0].keys() == {"time", "pos_x", "pos_z", "rot_y"}
        for name in ("scenarioSettings.json", "environmentSettings.json", "participant_details.json"):
            ours, theirs = json.loads((session / name).read_text()), json.loads((sample / name).read_text())
            layout = re.compile(r"(start|end)_\d+")
            keys = [k for k in ours if not layout.fullmatch(k)]
            assert keys == [k for k in theirs if not layout.fullmatch(k)]
            assert {"start_1", "end_1"} <= ours.keys() or name != "scenarioSettings.json"


def test_release_headers_and_keys(small_release: SimulateResult) -> None:
    for session in sessions(small_release.out):
        header = (session / "trial_results.csv").read_text().splitlines()[0]
        assert header == RELEASE_RESULT_COLUMNS
        first = (session / "player_movement_T001.csv").read_text().splitlines()[:2]
        assert first[0] == "time,pos_x,pos_z,rot_y,Sound On,Lights On"
        assert first[1].endswith((",True,True", ",False,True"))
        scenario = json.loads((session / "scenarioSettings.json").read_text())
        assert {"n_training_trials", "n_testing_trials", "trial_time", "start_1", "end_1"} <= scenario.keys()
        score = json.loads((session / "scoreSettings.json").read_text())
        assert {"keyword", "speed_coeff", "acc_coeff", "alpha_t", "alpha_d", "scaling_factor"} <= score.keys()
        assert {r["scoring_method"] for r in results(session)} == {score["keyword"]}
        loco = json.loads((session / "locomotionSettings.json").read_text())
        assert loco == {"locomotion": "keyboard", "speed": 3, "rotation_speed": 85}


@pytest.mark.parametrize("which", ["small_release", "small_legacy"])
def test_movement_rows_are_defines(which: str, request: pytest.FixtureRequest) -> None:
    study: SimulateResult = request.getfixturevalue(which)
    for session in sessions(study.out):
        scenario = json.loads((session / "scenarioSettings.json").read_text())
        starts = [v for k, v in scenario.items() if k.startswith("start_")]
        previous_end = 0.0
        for res in results(session):
            path = session / res["player_movement_filename"]
            text = path.read_text()
            assert text.endswith("\n") and "\r" not in text and '"' not in text
            rows = movement(session, int(res["trial_num"]))
            assert rows[0]["time"] == res["start_time"]
            assert [float(rows[0][c]) for c in ("pos_x", "pos_z", "rot_y")] in [
                [float(v) for v in s] for s in starts
            ]
            times = [float(r["time"]) for r in rows]
            assert all(b > a for a, b in itertools.pairwise(times)), path
            assert float(res["end_time"]) > times[-1] >= float(res["start_time"]) >= previous_end
            previous_end = float(res["end_time"])
            gaps = [b - a for a, b in itertools.pairwise(times)]
            assert 1 / 130 < sorted(gaps)[len(gaps) // 2] < 1 / 55  # 60-120 Hz frames
            for r in rows:
                assert all(NUMBER_4.match(r[c]) for c in ("pos_x", "pos_z", "rot_y")), r
                assert NUMBER_4.match(r["time"]), r
                assert 0 <= float(r["rot_y"]) <= 360


def test_legacy_trials_start_on_the_frame_the_previous_one_ended(small_legacy: SimulateResult) -> None:
    for session in sessions(small_legacy.out):
        rows = results(session)
        assert all(a["end_time"] == b["start_time"] for a, b in itertools.pairwise(rows))


def test_trial_results_columns_are_consistent(small_release: SimulateResult) -> None:
    for session in sessions(small_release.out):
        rel = session.relative_to(small_release.out).as_posix()
        for n, res in enumerate(results(session), 1):
            assert res["directory"] == rel and res["experiment"] == session.parts[-3]
            assert res["ppid"] == session.parts[-2] and res["session_num"] == "1"
            assert int(res["trial_num"]) == n and res["block_num"] == ("1" if n <= 5 else "2")
            assert res["trial_num_in_block"] == str(n if n <= 5 else n - 5)
            rows = movement(session, n)
            xz = [(float(r["pos_x"]), float(r["pos_z"])) for r in rows]
            steps = sum(math.dist(a, b) for a, b in itertools.pairwise(xz))
            assert float(res["path_length"]) == pytest.approx(steps, abs=2e-3 + 1e-4 * len(rows))
            duration = float(res["end_time"]) - float(res["start_time"])
            assert float(res["time"]) == pytest.approx(duration, abs=2e-3)
            assert float(res["score"]) >= 0 and float(res["distance"]) >= 0


def test_log_participant_details_and_notes(small_release: SimulateResult) -> None:
    ages = set()
    for session in sessions(small_release.out):
        ppid = session.parts[-2]
        assert re.fullmatch(r"P_\d{12}", ppid)
        when = dt.datetime.strptime(ppid[2:], "%y%m%d%H%M%S")
        assert when.weekday() < 5 and 9 <= when.hour <= 18
        details = json.loads((session / "participant_details.json").read_text())
        assert list(details) == ["ppid", "age", "gender", "degree", "background"] and details["ppid"] == ppid
        ages.add(details["age"])
        notes = json.loads((session / "notes.json").read_text())
        assert notes["session_marked_as_bad"] is False and isinstance(notes["notes"], list)
        with (session / "log.csv").open(newline="") as handle:
            log = list(csv.DictReader(handle))
        assert list(log[0]) == ["timestamp", "log_type", "message"]
        assert any(re.search(r"C:\\Users\\[^\\]+\\.*participant_list\.csv", r["message"]) for r in log)
        endings = [r["timestamp"] for r in log if r["message"] == "Ending trial"]
        assert endings == [r["end_time"] for r in results(session)]
    assert len(ages) > 1
