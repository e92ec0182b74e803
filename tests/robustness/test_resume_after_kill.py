"""Training and validation are restartable: SIGKILL ``miracle train`` once its first curriculum stage is
checkpointed, and ``miracle validate-go1`` once its first scenario is written; the rerun resumes from there
(the finished stage or scenario is kept, not recomputed) and ends with what an uninterrupted run writes
(for validation: the same simulated results and episode recordings; wall-clock timings naturally differ)."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from pipeline.cli import main
from tests.robustness.study import REPO
from tests.stages.handoff.tiny_dataset import make_dataset


def _kill_when(argv: list[str], ready: Callable[[], bool], timeout: float = 300) -> bool:
    """Run ``python -m pipeline argv``; SIGKILL it as soon as ``ready()``. True if it was killed running."""
    proc = subprocess.Popen([sys.executable, "-m", "pipeline", *argv], cwd=REPO, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)  # fmt: skip
    deadline = time.monotonic() + timeout
    while proc.poll() is None and not ready() and time.monotonic() < deadline:
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode in (0, -signal.SIGKILL), err.decode()[-2000:]
    return proc.returncode == -signal.SIGKILL


@pytest.mark.slow
def test_train_killed_after_a_stage_resumes_from_its_checkpoint(
    tmp_path: Path, note: Callable[..., None]
) -> None:
    dataset = make_dataset(tmp_path / "dataset", flies=True)
    assert main(["tiers", str(dataset), "--count", "2", "--workers", "1", "--no-progress"]) == 0
    args = [
        "--epochs",
        "40",
        "--folds",
        "2",
        "--bc-epochs",
        "5",
        "--workers",
        "1",
        "--horizon",
        "24",
        "--no-progress",
    ]
    assert main(["train", str(dataset), "--out", str(tmp_path / "reference"), *args]) == 0
    run = tmp_path / "run"
    stage_1 = run / "checkpoints" / "final" / "stage_1.json"  # the first job: the exported model
    killed = _kill_when(["train", str(dataset), "--out", str(run), *args], stage_1.is_file)
    if not killed:
        pytest.skip("training finished before the kill landed (machine too fast for this dataset)")
    note(kills_survived=1)
    assert not (run / "metrics.json").exists(), "the kill must land before the run finished"
    assert main(["train", str(dataset), "--out", str(run), *args]) == 0
    timing = json.loads((run / "timing.json").read_text())
    # stage 1 came from its checkpoint, stage 2 was retrained
    assert timing["final"]["resumed_stages"] == [1], timing
    assert (run / "metrics.json").read_bytes() == (tmp_path / "reference" / "metrics.json").read_bytes()
    assert (run / "model.npz").read_bytes() == (tmp_path / "reference" / "model.npz").read_bytes()


SCENARIOS = [
    {"name": "a-near", "room_size": [6, 6], "start": [-1.0, -1.0, 0.3], "light": [0.5, 0.65, 0.6],
     "goal": [0.5, 0.5]},
    {"name": "b-left", "room_size": [6, 6], "start": [1.0, -1.0, 2.0], "light": [-0.5, 0.65, 0.6],
     "goal": [-0.5, 0.5]},
]  # fmt: skip


@pytest.mark.slow
def test_validation_killed_after_a_scenario_resumes(
    policy_dir: Path, tmp_path: Path, note: Callable[..., None]
) -> None:
    from stages.validate_go1 import Go1Config  # noqa: PLC0415 - mujoco
    from stages.validate_go1 import run as validate  # noqa: PLC0415

    policy = policy_dir
    scenarios = tmp_path / "scenarios.json"
    scenarios.write_text(json.dumps({"format_version": 1, "scenarios": SCENARIOS}))
    options = ["--scenarios", str(scenarios), "--model", "builtin", "--executor", "serial", "--baselines",
               "running_mean", "--timeout", "4", "--no-progress"]  # fmt: skip
    out = tmp_path / "go1"
    first = out / "scenarios" / "a-near.json"
    killed = _kill_when(["validate-go1", str(policy), "--out", str(out), *options], first.is_file)
    if not killed:
        pytest.skip("validation finished before the kill landed")
    note(kills_survived=1)
    config: dict[str, Any] = {"model": "builtin", "executor": "serial", "baselines": ("running_mean",),
                              "timeout_s": 4.0, "progress": False, "scenarios": scenarios}  # fmt: skip
    resumed = validate(Go1Config(policy=policy, out=out, **config))
    assert resumed.kept >= 1 and resumed.kept + resumed.ran == len(SCENARIOS)
    fresh = validate(Go1Config(policy=policy, out=tmp_path / "fresh", **config))
    assert fresh.kept == 0
    for s in SCENARIOS:  # every simulated result equal; only the wall-clock timings may differ
        name = f"scenarios/{s['name']}.json"
        assert _results(out / name) == _results(tmp_path / "fresh" / name), name
        episode = f"episodes/{s['name']}__policy.mcap"
        assert (out / episode).read_bytes() == (tmp_path / "fresh" / episode).read_bytes(), episode


def _results(path: Path) -> dict:
    record = json.loads(path.read_text(encoding="utf-8"))
    for result in record["results"].values():
        result.pop("wall_time_s"), result.pop("real_time_factor")
    return record
