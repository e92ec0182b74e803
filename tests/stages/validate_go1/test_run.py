"""The whole stage on a small trained policy: headless, resumable, recorded, refusing tampered artifacts."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pytest
from mcap.reader import make_reader

import schemas
from pipeline.cli import main
from schemas.errors import ArtifactError
from stages.validate_go1 import BASELINES, Go1Config, run
from stages.validate_go1.errors import Go1ConfigError
from stages.validate_go1.recorder import CHANNELS


def _scenarios_file(tmp_path: Path) -> Path:
    scenarios = [
        {"name": "near", "room_size": [10, 10], "start": [-1.5, -1.0, 0.3], "light": [1.0, 1.15, 0.6],
         "goal": [1.0, 1.0], "push": {"time_s": 2.0, "force": [0.0, 40.0], "duration_s": 0.1}},
        {"name": "small-room", "room_size": [6, 5], "start": [2.0, -1.5, 3.0], "goal": [-1.1, 0.6],
         "light_orbit": {"radius_m": 0.75, "phase_rad": 2.0}, "goal_radius": 0.5, "friction_scale": 0.8,
         "trunk_mass_delta": 1.0, "group": "hidden"},
    ]  # fmt: skip
    path = tmp_path / "scenarios.json"
    path.write_text(json.dumps({"format_version": 1, "scenarios": scenarios}))
    return path


def _config(small_policy: Path, out: Path, scenarios: Path, **kw) -> Go1Config:
    settings = {"model": "builtin", "executor": "serial", "timeout_s": 20.0, "progress": False, **kw}
    return Go1Config(policy=small_policy, out=out, scenarios=scenarios, **settings)


def test_validation_runs_headless_and_resumes(
    small_policy: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.setenv("MUJOCO_GL", "disable")
    out = tmp_path / "report"
    result = run(_config(small_policy, out, _scenarios_file(tmp_path)))
    s = result.summary
    assert result.ran == 2 and result.kept == 0
    schemas.validate("miracle.go1_summary", json.loads((out / "summary.json").read_text()), "summary")
    assert s["episodes"] == 2 and s["falls"] == 0  # (a 5-epoch policy: its success is not the point here)
    assert set(s["baselines"]) == set(BASELINES)
    assert (
        s["baselines"]["running_mean"]["success_rate"] == 1.0
        and s["baselines"]["oracle"]["success_rate"] == 1.0
    )
    assert set(s["groups"]) == {"novel", "hidden", "with_push"} and s["groups"]["hidden"]["episodes"] == 1
    for b, cmp in s["comparisons"]["hidden"].items():  # policy minus baseline, on the same scenario
        want = s["groups"]["hidden"]["success_rate"] - s["baselines_by_group"][b]["hidden"]["success_rate"]
        assert cmp["success_difference"] == pytest.approx(want) and cmp["ci95"][0] <= want <= cmp["ci95"][1]
    lo, hi = s["success_ci95"]
    assert lo <= s["success_rate"] <= hi
    rtf = s["real_time_factor"]  # reported, not judged: speed is measured by bench/, not by tests
    assert isinstance(rtf, float) and math.isfinite(rtf) and rtf > 0.0 and s["model"]["source"] == "builtin"
    assert [x["name"] for x in s["scenarios"]] == ["near", "small-room"]
    assert (out / "paths.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "paths.png" in (out / "index.html").read_text()
    mcap = out / "episodes" / "near__policy.mcap"
    with mcap.open("rb") as f:
        reader = make_reader(f)
        topics = {c.topic: c for c in reader.get_summary().channels.values()}
        assert set(topics) == {t for t, _ in CHANNELS} and all(t.startswith("/robot/") for t in topics)
        f.seek(0)
        n_pose, ids = 0, set()
        for schema, channel, message in make_reader(f).iter_messages():
            doc = json.loads(message.data)
            schemas.validate(schema.name, doc, channel.topic)
            n_pose += channel.topic == "/robot/pose"
            ids |= {e["id"] for e in doc.get("entities", [])}
        assert n_pose > 20 and "robot_body" in ids and all(i.startswith("robot_") for i in ids)
    again = run(_config(small_policy, out, _scenarios_file(tmp_path)))
    assert again.ran == 0 and again.kept == 2
    assert again.summary["scenarios"] == s["scenarios"]
    (out / "episodes" / "small-room__random.mcap").unlink()  # a lost recording: that scenario reruns
    third = run(_config(small_policy, out, _scenarios_file(tmp_path)))
    assert third.ran == 1 and third.kept == 1 and (out / "episodes" / "small-room__random.mcap").is_file()


def test_changed_settings_rerun_only_what_changed(small_policy: Path, tmp_path: Path) -> None:
    out = tmp_path / "report"
    path = _scenarios_file(tmp_path)
    run(_config(small_policy, out, path, baselines=()))
    doc = json.loads(path.read_text())
    doc["scenarios"][1]["goal"] = [-1.0, 0.7]
    path.write_text(json.dumps(doc))
    result = run(_config(small_policy, out, path, baselines=()))
    assert result.ran == 1 and result.kept == 1 and result.summary["baselines"] == {}


def test_reruns_write_the_same_bytes(small_policy: Path, tmp_path: Path) -> None:
    path = _scenarios_file(tmp_path)
    doc = json.loads(path.read_text())
    path.write_text(json.dumps({**doc, "scenarios": doc["scenarios"][:1]}))
    for out in ("a", "b"):
        run(_config(small_policy, tmp_path / out, path, baselines=("random",), resume=False, timeout_s=8.0))
    for name in ("near__policy.mcap", "near__random.mcap"):
        assert (tmp_path / "a" / "episodes" / name).read_bytes() == (
            tmp_path / "b" / "episodes" / name
        ).read_bytes()
    a, b = (json.loads((tmp_path / o / "scenarios" / "near.json").read_text()) for o in ("a", "b"))
    for rec in (a, b):
        for r in rec["results"].values():
            r.pop("wall_time_s"), r.pop("real_time_factor")
    assert a == b


def test_tampered_artifact_is_refused(small_policy: Path, tmp_path: Path) -> None:
    policy = tmp_path / "policy"
    shutil.copytree(small_policy, policy)
    weights = policy / "reward.npz"
    blob = bytearray(weights.read_bytes())
    blob[len(blob) // 2] ^= 0xFF
    weights.write_bytes(bytes(blob))
    with pytest.raises(ArtifactError, match="sha256"):
        run(_config(policy, tmp_path / "report", _scenarios_file(tmp_path)))
    assert not (tmp_path / "report").exists()


def test_cli_reports_and_refuses(small_policy: Path, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "cli"
    scen = _scenarios_file(tmp_path)
    argv = ["validate-go1", str(small_policy), "--out", str(out), "--scenarios", str(scen),
            "--model", "builtin", "--executor", "serial", "--baselines", "circle_fit", "--timeout", "20",
            "--no-progress"]  # fmt: skip
    assert main(argv) == 0
    assert "validate-go1: success" in capsys.readouterr().out
    assert (out / "run_record.json").is_file()
    assert main(["validate-go1", str(tmp_path / "nothing"), "--out", str(out)]) == 2
    assert "not a policy artifact" in capsys.readouterr().err


def test_human_trials_join_the_suite_with_distances_to_the_humans(small_policy: Path, tmp_path: Path) -> None:
    from tests.stages.handoff.tiny_dataset import make_dataset  # noqa: PLC0415

    dataset = make_dataset(tmp_path / "dataset")
    path = tmp_path / "one.json"
    one = {
        "name": "near",
        "room_size": [10, 10],
        "start": [-1.5, -1.0, 0.3],
        "light": [1.0, 1.15],
        "goal": [1.0, 1.0],
    }
    path.write_text(json.dumps({"format_version": 1, "scenarios": [one]}))
    out = tmp_path / "report"
    config = _config(
        small_policy,
        out,
        path,
        baselines=("chase", "running_mean"),
        human_baselines=("running_mean",),  # chase runs on "near" only
        humans=dataset,
        timeout_s=25.0,
    )
    s = run(config).summary
    assert [x["name"] for x in s["scenarios"]] == ["near", "human00"] and "human" in s["groups"]
    assert s["baselines"]["chase"]["episodes"] == 1 and set(s["comparisons"]["human"]) == {"running_mean"}
    assert not (out / "episodes" / "human00__chase.mcap").exists()
    assert run(config).kept == 2  # a rerun keeps both, the human trial without chase's episode
    like = s["likeness"]
    assert set(like) == {"policy", "running_mean"} and all(v["episodes"] == 1 for v in like.values())
    assert 0.0 < like["policy"]["dtw_m"] <= like["policy"]["frechet_m"]
    assert like["policy"]["frechet_at_end"] in (0, 1) and like["policy"]["end_gap_m"] >= 0.0  # schema-checked
    record = json.loads((out / "scenarios" / "human00.json").read_text())
    assert record["human"]["episode"].startswith("p-") and record["human"]["path"][0] == [0.0, -4.0]


def test_the_policys_plans_never_enter_a_blocked_cell(small_policy: Path) -> None:
    import numpy as np  # noqa: PLC0415

    from stages.common.nav.policy import Policy  # noqa: PLC0415
    from stages.validate_go1.navigator import LightMemory  # noqa: PLC0415
    from stages.validate_go1.planning import PolicyPlanner  # noqa: PLC0415
    from stages.validate_go1.sensing import LightReading  # noqa: PLC0415

    policy = Policy.load(small_policy)
    wall = ((0.0, 0.0, 0.1, 3.5),)  # a partition across the room's middle, gaps at both ends
    planner = PolicyPlanner(policy, (10.0, 10.0), wall)
    seen = LightMemory(planner.cue_spec)
    for t in np.arange(0.0, 6.0, 0.1):
        seen.add(float(t), LightReading(True, 0.0, 1.0, (3.0 + float(np.cos(t)), float(np.sin(t)))))
    free = PolicyPlanner(policy, (10.0, 10.0))
    for start in ([-3.0, 0.0], [-3.0, 2.0], [-4.0, -4.0]):
        cells = planner.plan(np.array(start), seen, 6.0)
        assert not planner.blocked[planner.grid.state_of(cells)].any()
        if cells[:, 0].max() > 0:  # it got to the light's side (the policy may exit before): round an end
            assert np.abs(cells[cells[:, 0] > -0.5, 1]).max() > 3.5
    assert planner.blocked.sum() >= 14 and not free.blocked.any()


def test_the_chance_timeout_cuts_chase_and_random_short_and_is_reported(
    small_policy: Path, tmp_path: Path
) -> None:
    from stages.validate_go1.config import episode_timeout  # noqa: PLC0415

    assert episode_timeout("random", None, 60.0, 30.0, human=False) == 30.0
    assert episode_timeout("chase", 120.0, 60.0, 30.0, human=False) == 30.0  # caps a scenario's own limit
    assert episode_timeout("chase", None, 60.0, 30.0, human=True) == 60.0  # a human trial's path is whole
    assert episode_timeout("policy", None, 60.0, 30.0, human=False) == 60.0
    assert episode_timeout("random", 20.0, 60.0, None, human=False) == 20.0
    with pytest.raises(Go1ConfigError, match="chance-timeout"):
        _config(small_policy, tmp_path, _scenarios_file(tmp_path), chance_timeout_s=0.5)
    path = _scenarios_file(tmp_path)
    doc = json.loads(path.read_text())
    path.write_text(json.dumps({**doc, "scenarios": doc["scenarios"][1:]}))  # the hidden goal
    config = _config(
        small_policy, tmp_path / "r", path, baselines=("random",), chance_timeout_s=3.0, record=False
    )
    s = run(config).summary
    (row,) = s["scenarios"]
    assert row["baselines"]["random"]["sim_time_s"] <= 3.0 + 1e-6 < row["policy"]["sim_time_s"]
    assert s["settings"]["timeout_s"] == 20.0 and s["settings"]["chance_timeout_s"] == 3.0
    assert "chase and random stop at 3 s" in (tmp_path / "r" / "index.html").read_text()
