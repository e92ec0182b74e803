"""The collect server end to end without a browser: what it writes is DeFINE's format and ingests cleanly."""

from __future__ import annotations

import asyncio
import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest

from schemas.errors import InputError
from stages.collect.writer import allocate_session
from stages.common.define.format import parse_minijson
from stages.common.io.atomic import atomic_write_text
from stages.common.io.episode_io import read_episode
from stages.ingest import IngestConfig
from stages.ingest import run as ingest
from tests.stages.collect.helpers import session_body, study_client, walk

NUMBER_4 = re.compile(r"^-?\d+(\.\d{0,3}[1-9])?$")  # "0.####": at most 4 decimals, no trailing zeros


async def _play(out: Path, ppid: str = "P_240102093000") -> list[dict]:
    """One whole session of straight walks (training: to goal 1; test: to the goal its fly circles)."""
    replies = []
    async with study_client(out) as (client, study):
        started = await client.post("/api/sessions", json=session_body(ppid))
        assert started.status == 201, await started.text()
        session = await started.json()
        t = 12.5
        goals = study.settings.goals
        for spec in session["trials"]:
            goal = goals[0] if spec["fly_goals"] is None else goals[spec["fly_goals"][0]]
            body = {"ppid": ppid, **walk(spec, goal, t + 0.5)}
            n = len(body["frames"]["t"])
            body["frames"]["sound"] = [i < n // 2 for i in range(n)]  # switched off half-way
            reply = await client.post(
                f"/api/sessions/{session['session']}/trials/{spec['trial_num']}", json=body
            )
            assert reply.status == 201, await reply.text()
            replies.append(await reply.json())
            t = body["end"]["t"]
        board = await client.post(f"/api/sessions/{session['session']}/nickname", json={"nickname": "ada"})
        assert board.status == 200
        assert (await board.json())["leaderboard"][0]["nickname"] == "ada"
    return replies


def test_a_session_is_written_in_define_format(tmp_path: Path) -> None:
    out = tmp_path / "raw"
    replies = asyncio.run(_play(out))
    # delayed feedback: scores only with the last trial of each block
    assert ["block" in r for r in replies] == [False, True, False, True]
    assert [len(r["block"]["scores"]) for r in replies if "block" in r] == [2, 2]
    folder = out / "scenario1_keyboard" / "P_240102093000" / "S001"
    names = sorted(p.name for p in folder.iterdir())
    assert names == sorted(
        [f"player_movement_T00{i}.csv" for i in range(1, 5)]
        + ["trial_results.csv", "log.csv", "participant_details.json", "notes.json"]
        + [
            "scenarioSettings.json",
            "environmentSettings.json",
            "locomotionSettings.json",
            "scoreSettings.json",
        ]
    )
    details = parse_minijson((folder / "participant_details.json").read_text())
    assert details == {
        "ppid": "P_240102093000",
        "age": 34,
        "gender": "Female",
        "degree": "Master's",
        "background": "likes maps",
    }
    scenario = parse_minijson((folder / "scenarioSettings.json").read_text())
    assert scenario["n_training_trials"] == 2 and scenario["n_testing_trials"] == 2
    assert (folder / "scenarioSettings.json").read_text().startswith('{\n        "n_training_trials": 2,')
    lines = (folder / "player_movement_T001.csv").read_text().splitlines()
    assert lines[0] == "time,pos_x,pos_z,rot_y,Sound On,Lights On"
    assert lines[1] == "13,-4.5,-4.5,45,True,True"  # row 0: the start pose at the trial's start time
    rows_sound = []
    for line in lines[1:]:
        t, x, z, yaw, sound, lights = line.split(",")
        assert all(NUMBER_4.match(v) for v in (t, x, z, yaw)), line
        assert lights == "True"
        rows_sound.append(sound)
    half = len(rows_sound) // 2
    assert rows_sound == ["True"] * half + ["False"] * (len(rows_sound) - half)
    rows = list(csv.DictReader((folder / "trial_results.csv").open()))
    assert [r["block_num"] for r in rows] == ["1", "1", "2", "2"]
    assert all(r["scoring_method"] == "accuracy" for r in rows)
    assert all(float(r["distance"]) < 0.06 for r in rows)  # every walk ended on its goal
    assert all(r["directory"] == "scenario1_keyboard/P_240102093000/S001" for r in rows)
    log = (folder / "log.csv").read_text().splitlines()
    assert log[0] == "timestamp,log_type,message" and len(log) == 5
    assert all(line.endswith(",Log,Ending trial") for line in log[1:])
    board = json.loads((out / ".miracle-collect" / "leaderboard.json").read_text())
    assert board["entries"][0]["nickname"] == "ada" and "ppid" not in json.dumps(board)


async def _fixed_walks(out: Path, seed: int) -> list[int | None]:
    """A session in which every trial walks to goal 1, whatever goal the test trial's fly circles."""
    async with study_client(out, seed=seed) as (client, study):
        session = await (await client.post("/api/sessions", json=session_body())).json()
        t = 12.5
        for spec in session["trials"]:
            body = {"ppid": "P_240102093000", **walk(spec, study.settings.goals[0], t + 0.5)}
            reply = await client.post(
                f"/api/sessions/{session['session']}/trials/{spec['trial_num']}", json=body
            )
            assert reply.status == 201
            t = body["end"]["t"]
        return [spec["fly_goals"] and spec["fly_goals"][0] for spec in session["trials"]]


def test_ground_truth_stays_out_of_the_logs(tmp_path: Path) -> None:
    """The server knows each test trial's active goal; no byte depends on it but distance and score."""
    actives = {seed: asyncio.run(_fixed_walks(tmp_path / str(seed), seed)) for seed in range(6)}
    a, b = next((a, b) for a in actives for b in actives if actives[a] != actives[b])
    folders = [tmp_path / str(s) / "scenario1_keyboard" / "P_240102093000" / "S001" for s in (a, b)]
    for name in sorted(p.name for p in folders[0].iterdir()):
        if name != "trial_results.csv":
            assert (folders[0] / name).read_bytes() == (folders[1] / name).read_bytes(), name
    rows = [list(csv.DictReader((f / "trial_results.csv").open())) for f in folders]
    for ra, rb in zip(*rows, strict=True):
        same = {k: v for k, v in ra.items() if k not in ("distance", "score")}
        assert same == {k: v for k, v in rb.items() if k not in ("distance", "score")}
    assert [r["distance"] for r in rows[0]] != [r["distance"] for r in rows[1]]


def test_what_it_writes_ingests_with_every_row_and_every_goal(tmp_path: Path) -> None:
    out = tmp_path / "raw"
    asyncio.run(_play(out, "P_240102093000"))
    asyncio.run(_play(out, "P_240102101500"))
    result_dir = tmp_path / "dataset"
    ingest(IngestConfig(raw=out, out=result_dir, key=tmp_path / "k.key", new_key=True, progress=False))
    manifest = json.loads((result_dir / "manifest.json").read_text())
    report = json.loads((result_dir / "reports" / "ingest_report.json").read_text())
    assert manifest["counts"]["episodes"] == 8 and manifest["rejected"] == []
    assert report["rows"]["kept"] == report["rows"]["source"] and not report["rows"]["dropped"]
    assert report["goal_resolution"] == {"distance_match": 8}


def test_session_numbers_follow_define(tmp_path: Path) -> None:
    """A second session of the same ppid goes to S002; folders are never shared."""
    first, n1 = allocate_session(tmp_path, "scenario1_keyboard", "P_1")
    second, n2 = allocate_session(tmp_path, "scenario1_keyboard", "P_1")
    assert (n1, n2) == (1, 2) and first.name == "S001" and second.name == "S002"


def test_a_failed_write_is_a_507_and_the_same_post_then_completes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Disk full between the movement file and the results: refused, nothing counted; the retry writes all."""
    real = atomic_write_text
    failures = {"trial_results.csv": 1}

    def flaky(path: Path, text: str) -> None:
        if failures.get(path.name, 0) > 0:
            failures[path.name] -= 1
            raise InputError(f"{path}: write failed (No space left on device)")
        real(path, text)

    monkeypatch.setattr("stages.collect.writer.atomic_write_text", flaky)
    out = tmp_path / "raw"

    async def run() -> tuple[int, str, int, int]:
        async with study_client(out) as (client, study):
            session = await (await client.post("/api/sessions", json=session_body())).json()
            spec = session["trials"][0]
            body = {"ppid": "P_240102093000", **walk(spec, study.settings.goals[0], 13.0)}
            url = f"/api/sessions/{session['session']}/trials/1"
            first = await client.post(url, json=body)
            reason = (await first.json())["error"]
            second = await client.post(url, json=body)
            third = await client.post(url, json=body)
            return first.status, reason, second.status, third.status

    first, reason, second, third = asyncio.run(run())
    assert (first, second, third) == (507, 201, 409) and "No space left" in reason
    folder = out / "scenario1_keyboard" / "P_240102093000" / "S001"
    assert len(list(csv.DictReader((folder / "trial_results.csv").open()))) == 1
    assert sorted(p.name for p in folder.glob("player_movement_*")) == ["player_movement_T001.csv"]


def _fly_at(walks: dict, index: int, goal: tuple[float, float], radius: float, t: np.ndarray) -> np.ndarray:
    """The page's Fly.at(t) (app.js) for the served walk ``index``."""
    walk = walks["flies"][index]
    k = np.minimum(
        np.floor(np.maximum(t - walks["t0"], 0) / walks["dt"] + 1e-9).astype(int), len(walk["offset"]) - 1
    )
    r = np.maximum(radius + np.asarray(walk["offset"])[k], 0)
    return np.column_stack((goal[0] + np.cos(t) * r, goal[1] + np.sin(t) * r))  # fly_speed 1


def test_the_fly_the_page_draws_is_the_stimulus_ingest_writes(tmp_path: Path) -> None:
    out = tmp_path / "raw"

    async def run() -> list[tuple[dict, dict]]:
        served = []
        async with study_client(out) as (client, study):
            session = await (await client.post("/api/sessions", json=session_body())).json()
            t = 12.5
            for spec in session["trials"]:
                body = {"ppid": "P_240102093000", **walk(spec, study.settings.goals[0], t + 0.5)}
                base = f"/api/sessions/{session['session']}/trials/{spec['trial_num']}"
                walks = await client.post(base + "/fly", json={"t0": body["frames"]["t"][0]})
                assert walks.status == 200
                served.append((spec, await walks.json()))
                late = await client.post(base + "/fly", json={"t0": body["frames"]["t"][0] + 1.0})
                assert late.status == 409  # one fly start per trial
                assert (await client.post(base, json=body)).status == 201
                t = body["end"]["t"]
        return served

    served = asyncio.run(run())
    dataset = tmp_path / "dataset"
    ingest(IngestConfig(raw=out, out=dataset, key=tmp_path / "k.key", new_key=True, progress=False))
    manifest = json.loads((dataset / "manifest.json").read_text())
    folder = out / "scenario1_keyboard" / "P_240102093000" / "S001"
    goals = [(3.0, -4.0), (-4.0, 3.0)]
    for entry in manifest["episodes"]:
        spec, walks = served[entry["trial"] - 1]
        episode = read_episode(dataset / entry["path"])
        resolved = goals.index(tuple(episode.meta["active_goal"]))
        shown = list(range(2)) if spec["fly_goals"] is None else spec["fly_goals"]
        movement = (folder / f"player_movement_T{entry['trial']:03d}.csv").read_text().splitlines()[1:]
        t_raw = np.array([float(line.split(",")[0]) for line in movement])
        drawn = _fly_at(walks, shown.index(resolved), goals[resolved], spec["fly_radius"], t_raw)
        assert np.nanmax(np.abs(drawn - episode.stimulus_xy)) < 1e-3
