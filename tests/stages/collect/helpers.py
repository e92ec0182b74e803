"""A study server in-process (aiohttp's test client) and trials a keyboard walker could have produced."""

from __future__ import annotations

import math
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any

import numpy as np
from aiohttp.test_utils import TestClient, TestServer

from stages.collect import DEFAULT_SETTINGS, load_settings
from stages.collect.server import build_app
from stages.collect.study import Study

DETAILS = {"age": 34, "gender": "Female", "degree": "Master's", "background": "likes maps"}


def session_body(ppid: str = "P_240102093000", app_time: float = 12.5) -> dict[str, Any]:
    return {"consent": True, "ppid": ppid, "details": dict(DETAILS), "app_time": app_time}


@asynccontextmanager
async def study_client(
    out: Path, *, trials_per_block: int = 2, token: str | None = None, seed: int = 7
) -> AsyncIterator[tuple[TestClient, Study]]:
    settings = load_settings(
        DEFAULT_SETTINGS,
        scenario="scenario1",
        environment="default",
        locomotion="keyboard",
        scoring="Method 2",
        trials_per_block=trials_per_block,
    )
    study = Study(out, settings, np.random.SeedSequence(seed))
    client = TestClient(TestServer(build_app(study, token), host="127.0.0.1"))
    await client.start_server()
    try:
        yield client, study
    finally:
        await client.close()


def walk(spec: dict[str, Any], goal: tuple[float, float], t0: float, hz: float = 60.0) -> dict[str, Any]:
    """Frames of a walker turning on the spot toward ``goal``, then walking to it at 1.5 m/s."""
    x, z, yaw = float(spec["start"][0]), float(spec["start"][1]), float(spec["start"][2]) % 360
    want = math.degrees(math.atan2(goal[0] - x, goal[1] - z)) % 360
    ts, xs, zs, yaws = [], [], [], []
    t = t0
    dt = 1.0 / hz
    while True:
        ts.append(round(t, 4))
        xs.append(x)
        zs.append(z)
        yaws.append(yaw)
        t += dt
        err = (want - yaw + 180) % 360 - 180
        if abs(err) > 1:
            yaw = (yaw + max(-85 * dt, min(85 * dt, err))) % 360
            continue
        d = math.hypot(goal[0] - x, goal[1] - z)
        if d < 0.05:
            break
        step = min(1.5 * dt, d)
        x += (goal[0] - x) / d * step
        z += (goal[1] - z) / d * step
    end = {"t": round(t, 4), "x": x, "z": z, "by": "participant"}
    return {"frames": {"t": ts, "x": xs, "z": zs, "yaw": yaws}, "end": end}


def files_under(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.is_file())


async def play_trials(
    client: TestClient, study: Study, session: dict[str, Any], ppid: str, t: float = 12.5
) -> float:
    """Post every trial of ``session`` (straight walks to goal 1, the first after ``t``); return the last
    trial's end time."""
    for spec in session["trials"]:
        body = {"ppid": ppid, **walk(spec, study.settings.goals[0], t + 0.5)}
        reply = await client.post(f"/api/sessions/{session['session']}/trials/{spec['trial_num']}", json=body)
        assert reply.status == 201, await reply.text()
        t = body["end"]["t"]
    return t
