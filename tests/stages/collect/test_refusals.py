"""Issue 20's refusals: ids that name more than one plain folder, non-finite numbers, trials past the last,
a nickname that is the participant id. Each is refused with a reason, writes nothing and changes no state."""

from __future__ import annotations

import asyncio
import json
from pathlib import Path
from typing import Any

import pytest

from stages.ingest import IngestConfig
from stages.ingest import run as ingest
from tests.stages.collect.helpers import files_under, play_trials, session_body, study_client, walk

PPID = "P_240102093000"
NON_FINITE = ("NaN", "Infinity", "-Infinity", "1e999", "-1e999")
DEVICE_NAMES = ("CON", "nul", "AUX", "Prn", "COM1", "com9", "LPT1", "lpt0", "CON.txt", "nul.tar.gz", "Aux.")


def _raw(text: str) -> dict[str, Any]:
    return {"data": text, "headers": {"Content-Type": "application/json"}}


async def _start(client: Any, ppid: str = PPID) -> dict[str, Any]:
    reply = await client.post("/api/sessions", json=session_body(ppid))
    assert reply.status == 201, await reply.text()
    session: dict[str, Any] = await reply.json()
    return session


@pytest.mark.parametrize("ppid", ["P_1\n", "abc\n", "P_1\r\n", "\nP_1", "P_1\n\n"])
def test_a_ppid_with_a_line_break_is_refused(tmp_path: Path, ppid: str) -> None:
    async def run() -> tuple[int, int, str]:
        async with study_client(tmp_path / "raw") as (client, study):
            started = await client.post("/api/sessions", json=session_body(ppid))
            session = await _start(client)
            body = {"ppid": ppid, **walk(session["trials"][0], study.settings.goals[0], 13.0)}
            trial = await client.post(f"/api/sessions/{session['session']}/trials/1", json=body)
            return started.status, trial.status, (await started.json())["error"]

    session_status, trial_status, reason = asyncio.run(run())
    assert (session_status, trial_status) == (422, 422) and "ppid" in reason
    assert [p.name for p in (tmp_path / "raw" / "scenario1_keyboard").iterdir()] == [PPID]


@pytest.mark.parametrize("ppid", DEVICE_NAMES)
def test_a_windows_device_name_is_refused_as_ppid(tmp_path: Path, ppid: str) -> None:
    async def run() -> tuple[int, str]:
        async with study_client(tmp_path / "raw") as (client, _study):
            reply = await client.post("/api/sessions", json=session_body(ppid))
            return reply.status, (await reply.json())["error"]

    status, reason = asyncio.run(run())
    assert status == 422 and "ppid" in reason
    if "." not in ppid:  # a dot is refused by the pattern already
        assert f"{ppid!r} is refused: names the session's folder: not a Windows device name" in reason
    assert not (tmp_path / "raw").exists() or files_under(tmp_path / "raw") == []


@pytest.mark.parametrize("ppid", ["CONS", "Nulla", "COM10", "LPT", "AUX_2", "P_CON"])
def test_names_that_only_start_like_a_device_are_fine(tmp_path: Path, ppid: str) -> None:
    async def run() -> int:
        async with study_client(tmp_path / "raw") as (client, _study):
            return (await client.post("/api/sessions", json=session_body(ppid))).status

    assert asyncio.run(run()) == 201


@pytest.mark.parametrize("value", NON_FINITE)
def test_a_non_finite_app_time_creates_no_session(tmp_path: Path, value: str) -> None:
    text = json.dumps(session_body(PPID)).replace('"app_time": 12.5', f'"app_time": {value}')
    assert value in text

    async def run() -> tuple[int, str]:
        async with study_client(tmp_path / "raw") as (client, study):
            reply = await client.post("/api/sessions", **_raw(text))
            assert study.sessions == {} and study.counts.sessions == 0
            return reply.status, (await reply.json())["error"]

    status, reason = asyncio.run(run())
    assert status == 400 and "finite" in reason
    assert not (tmp_path / "raw").exists() or files_under(tmp_path / "raw") == []


@pytest.mark.parametrize("value", NON_FINITE)
def test_a_non_finite_fly_start_is_refused_and_not_kept(tmp_path: Path, value: str) -> None:
    """The refused request leaves the session as it was: a valid fly request and trial 1 then pass."""

    async def run() -> tuple[int, str, int, int]:
        async with study_client(tmp_path / "raw") as (client, study):
            session = await _start(client)
            url = f"/api/sessions/{session['session']}/trials/1"
            bad = await client.post(url + "/fly", **_raw(f'{{"t0": {value}}}'))
            assert study.sessions[session["session"]].fly_starts == {}
            body = {"ppid": PPID, **walk(session["trials"][0], study.settings.goals[0], 13.0)}
            fly = await client.post(url + "/fly", json={"t0": body["frames"]["t"][0]})
            trial = await client.post(url, json=body)
            return bad.status, (await bad.json())["error"], fly.status, trial.status

    bad, reason, fly, trial = asyncio.run(run())
    assert bad == 400 and "finite" in reason
    assert (fly, trial) == (200, 201)


def _every_number(body: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """The path of every number in ``body`` (one element of each list)."""
    if isinstance(body, dict):
        return [p for k, v in body.items() for p in _every_number(v, (*path, k))]
    if isinstance(body, list):
        return _every_number(body[min(3, len(body) - 1)], (*path, min(3, len(body) - 1))) if body else []
    return [path] if isinstance(body, int | float) and not isinstance(body, bool) else []


def _with_marker(body: Any, path: tuple[Any, ...]) -> Any:
    copy = json.loads(json.dumps(body))
    node = copy
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = "__NUMBER__"
    return copy


def test_every_number_of_a_trial_is_refused_when_not_finite(tmp_path: Path) -> None:
    async def run() -> list[tuple[str, int]]:
        async with study_client(tmp_path / "raw") as (client, study):
            session = await _start(client)
            body = {"ppid": PPID, **walk(session["trials"][0], study.settings.goals[0], 13.0)}
            url = f"/api/sessions/{session['session']}/trials/1"
            before = files_under(tmp_path / "raw")
            statuses = []
            for path in _every_number(body):
                for value in ("NaN", "1e999", "1" + "0" * 400):
                    text = json.dumps(_with_marker(body, path)).replace('"__NUMBER__"', value)
                    reply = await client.post(url, **_raw(text))
                    statuses.append(("/".join(map(str, path)) + "=" + value[:8], reply.status))
            assert files_under(tmp_path / "raw") == before
            assert (await client.post(url, json=body)).status == 201  # the session is as it was
            return statuses

    statuses = asyncio.run(run())
    assert len(statuses) == 3 * 7  # frames t, x, z, yaw and end t, x, z
    assert all(status == 400 for _path, status in statuses), statuses


def test_posts_after_the_last_trial_are_a_409(tmp_path: Path) -> None:
    async def run() -> list[tuple[int, str]]:
        async with study_client(tmp_path / "raw") as (client, study):
            session = await _start(client)
            end = await play_trials(client, study, session, PPID)
            n = len(session["trials"]) + 1
            url = f"/api/sessions/{session['session']}/trials/{n}"
            spec = {**session["trials"][-1], "trial_num": n}
            replies = [
                await client.post(url + "/fly", json={"t0": end + 1.0}),
                await client.post(url, json={"ppid": PPID, **walk(spec, study.settings.goals[0], end + 1.0)}),
            ]
            return [(r.status, (await r.json())["error"]) for r in replies]

    for status, reason in asyncio.run(run()):
        assert status == 409 and "no more trials" in reason and "4 trials" in reason


@pytest.mark.parametrize(
    "nickname", [PPID, PPID.lower(), f"{PPID}  ", "p 240102093000", "P-240102093000", "ada P_240102093000"]
)
def test_a_nickname_holding_the_ppid_is_refused(tmp_path: Path, nickname: str) -> None:
    async def run() -> tuple[int, str, int, list[dict[str, Any]]]:
        async with study_client(tmp_path / "raw") as (client, study):
            session = await _start(client)
            await play_trials(client, study, session, PPID)
            url = f"/api/sessions/{session['session']}/nickname"
            refused = await client.post(url, json={"nickname": nickname})
            reason = (await refused.json())["error"]
            assert not (tmp_path / "raw" / ".miracle-collect" / "leaderboard.json").exists()
            accepted = await client.post(url, json={"nickname": "ada"})  # the session may still choose one
            return refused.status, reason, accepted.status, (await accepted.json())["leaderboard"]

    status, reason, accepted, board = asyncio.run(run())
    assert status == 422 and "participant id" in reason
    assert accepted == 200 and [e["nickname"] for e in board] == ["ada"]
    assert (
        PPID.lower() not in (tmp_path / "raw" / ".miracle-collect" / "leaderboard.json").read_text().lower()
    )


def test_ingest_rejects_a_session_whose_results_rows_do_not_parse(tmp_path: Path) -> None:
    """What the server wrote for a ppid ``"abc\\n"`` before it refused one: every results row split over
    lines. Ingest rejects each trial with a reason, never reads the session as aborted ("unresolved")."""
    raw = tmp_path / "raw"

    async def run() -> None:
        async with study_client(raw) as (client, study):
            for ppid in (PPID, "abc"):
                await play_trials(client, study, await _start(client, ppid), ppid)

    asyncio.run(run())
    experiment = raw / "scenario1_keyboard"
    broken = experiment / "abc\n"
    (experiment / "abc").rename(broken)
    for name in ("trial_results.csv", "participant_details.json"):
        path = broken / "S001" / name
        path.write_text(path.read_text().replace("abc", "abc\n"))
    assert len((broken / "S001" / "trial_results.csv").read_text().splitlines()) == 1 + 4 * 3
    dataset = tmp_path / "dataset"
    ingest(IngestConfig(raw=raw, out=dataset, key=tmp_path / "k.key", new_key=True, progress=False))
    manifest = json.loads((dataset / "manifest.json").read_text())
    report = json.loads((dataset / "reports" / "ingest_report.json").read_text())
    assert manifest["counts"]["episodes"] == 4
    assert len(manifest["rejected"]) == 4
    assert {r["reason"] for r in manifest["rejected"]} == {
        "no usable row for this trial in trial_results.csv"
    }
    assert report["goal_resolution"] == {"distance_match": 4}
