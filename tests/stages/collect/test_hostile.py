"""Hostile posts are refused with a 4xx and a reason, and write nothing."""

from __future__ import annotations

import asyncio
import json
import re
from pathlib import Path
from typing import Any

import pytest

from stages.collect.server import trial_limit
from tests.stages.collect.helpers import files_under, session_body, study_client, walk

PPID = "P_240102093000"


async def _refused(out: Path, post: Any, token: str | None = None) -> tuple[int, str, list[str], list[str]]:
    """Start a good session, then make ``post(client, session)``; return its status, reason, and the files
    before and after it."""
    async with study_client(out, token=token) as (client, study):
        headers = {"X-Miracle-Token": token} if token else {}
        started = await client.post("/api/sessions", json=session_body(PPID), headers=headers)
        assert started.status == 201
        session = await started.json()
        before = files_under(out)
        reply = await post(client, session, study)
        status = reply.status
        reason = (await reply.json())["error"]
        return status, reason, before, files_under(out)


def _trial(session: dict, study: Any, **change: Any) -> dict:
    spec = session["trials"][0]
    body = {"ppid": PPID, **walk(spec, study.settings.goals[0], 13.0)}
    body.update(change)
    return body


def _url(session: dict, n: int = 1) -> str:
    return f"/api/sessions/{session['session']}/trials/{n}"


def _traversal_session(client: Any, _s: dict, _st: Any) -> Any:
    return client.post("/api/sessions", json=session_body("../../../etc/passwd"))


def _dotted_session(client: Any, _s: dict, _st: Any) -> Any:
    return client.post("/api/sessions", json=session_body(".hidden"))


def _no_consent(client: Any, _s: dict, _st: Any) -> Any:
    return client.post("/api/sessions", json={**session_body("P_2"), "consent": False})


def _extra_field(client: Any, _s: dict, _st: Any) -> Any:
    body = session_body("P_2")
    body["details"]["email"] = "someone@example.org"
    return client.post("/api/sessions", json=body)


def _oversized(client: Any, s: dict, st: Any) -> Any:
    body = _trial(s, st)
    body["frames"]["t"] = body["frames"]["t"] + [0.0] * (trial_limit(120.0) // 2)
    return client.post(_url(s), data=json.dumps(body), headers={"Content-Type": "application/json"})


def _oversized_session(client: Any, _s: dict, _st: Any) -> Any:
    body = {**session_body("P_2"), "details": {**session_body()["details"], "background": "x" * 40_000}}
    return client.post("/api/sessions", json=body)


def _not_json(client: Any, s: dict, _st: Any) -> Any:
    return client.post(_url(s), data=b"{not json", headers={"Content-Type": "application/json"})


def _form_post(client: Any, s: dict, st: Any) -> Any:
    return client.post(_url(s), data=json.dumps(_trial(s, st)), headers={"Content-Type": "text/plain"})


def _other_participant(client: Any, s: dict, st: Any) -> Any:
    return client.post(_url(s), json=_trial(s, st, ppid="P_999999999999"))


def _out_of_order(client: Any, s: dict, st: Any) -> Any:
    return client.post(_url(s, 3), json=_trial(s, st))


def _unknown_session(client: Any, s: dict, st: Any) -> Any:
    return client.post("/api/sessions/nope/trials/1", json=_trial(s, st))


def _teleport(client: Any, s: dict, st: Any) -> Any:
    body = _trial(s, st)
    body["frames"]["x"][5] = 4.0
    return client.post(_url(s), json=body)


def _through_wall(client: Any, s: dict, st: Any) -> Any:
    body = _trial(s, st)
    n = len(body["frames"]["x"])
    body["frames"]["x"] = [-4.5 - 0.001 * i for i in range(n)]
    body["end"]["x"] = -4.5 - 0.001 * n
    return client.post(_url(s), json=body)


def _time_backwards(client: Any, s: dict, st: Any) -> Any:
    body = _trial(s, st)
    body["frames"]["t"][10] = body["frames"]["t"][9]
    return client.post(_url(s), json=body)


def _not_at_start(client: Any, s: dict, st: Any) -> Any:
    body = _trial(s, st)
    body["frames"]["x"][0] = 0.0
    return client.post(_url(s), json=body)


def _nan(client: Any, s: dict, st: Any) -> Any:
    text, n = re.subn(r'"yaw": \[[-0-9.e]+', '"yaw": [NaN', json.dumps(_trial(s, st)), count=1)
    assert n == 1
    return client.post(_url(s), data=text, headers={"Content-Type": "application/json"})


def _string_number(client: Any, s: dict, st: Any) -> Any:
    body = _trial(s, st)
    body["frames"]["x"][3] = "-4.4"
    return client.post(_url(s), json=body)


def _nickname_too_early(client: Any, s: dict, _st: Any) -> Any:
    return client.post(f"/api/sessions/{s['session']}/nickname", json={"nickname": "ada"})


def _nickname_markup(client: Any, s: dict, _st: Any) -> Any:
    return client.post(f"/api/sessions/{s['session']}/nickname", json={"nickname": "<script>"})


def _fly_out_of_order(client: Any, s: dict, _st: Any) -> Any:
    return client.post(_url(s, 2) + "/fly", json={"t0": 13.0})


def _fly_bad_time(client: Any, s: dict, _st: Any) -> Any:
    return client.post(_url(s) + "/fly", json={"t0": -1})


async def _row0_not_at_fly_start(client: Any, s: dict, st: Any) -> Any:
    assert (await client.post(_url(s) + "/fly", json={"t0": 12.9})).status == 200
    return await client.post(_url(s), json=_trial(s, st))


CASES = {
    "fly walks for a later trial": (_fly_out_of_order, 409, "trial 1 expected"),
    "fly walks before the session": (_fly_bad_time, 422, "t0"),
    "row 0 not where the fly started": (_row0_not_at_fly_start, 422, "where its fly started"),
    "ppid with path traversal": (_traversal_session, 422, "ppid"),
    "ppid starting with a dot": (_dotted_session, 422, "ppid"),
    "no consent": (_no_consent, 422, "consent"),
    "a field DeFINE does not ask": (_extra_field, 422, "email"),
    "oversized trial": (_oversized, 413, "exceeds"),
    "oversized session": (_oversized_session, 413, "exceeds"),
    "not JSON": (_not_json, 400, "not JSON"),
    "cross-site form content type": (_form_post, 415, "application/json"),
    "another participant in this session": (_other_participant, 409, "another participant"),
    "trial out of order": (_out_of_order, 409, "trial 1 expected"),
    "unknown session": (_unknown_session, 404, "unknown session"),
    "faster than DeFINE's walker": (_teleport, 422, "faster"),
    "beyond the walls": (_through_wall, 422, "beyond the walls"),
    "time not increasing": (_time_backwards, 422, "increase"),
    "row 0 not at the start": (_not_at_start, 422, "start"),
    "NaN": (_nan, 400, "NaN is not a finite number"),
    "a string for a number": (_string_number, 422, "schema"),
    "nickname before the end": (_nickname_too_early, 409, "after its last trial"),
    "nickname with markup": (_nickname_markup, 422, "nickname"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_hostile_post_is_refused_and_writes_nothing(tmp_path: Path, case: str) -> None:
    post, status, reason = CASES[case]
    got, why, before, after = asyncio.run(_refused(tmp_path / "raw", post))
    assert got == status, why
    assert reason in why
    assert after == before
    assert not any(".." in name or "etc" in name for name in after)


def test_a_second_post_of_the_same_trial_is_refused(tmp_path: Path) -> None:
    async def twice(client: Any, s: dict, st: Any) -> Any:
        body = _trial(s, st)
        first = await client.post(_url(s), json=body)
        assert first.status == 201
        return await client.post(_url(s), json=body)

    status, why, _before, _after = asyncio.run(_refused(tmp_path / "raw", twice))
    assert status == 409 and "trial 2 expected" in why


def test_token_is_required_when_set(tmp_path: Path) -> None:
    token = "t" * 24

    async def run() -> tuple[int, int, int]:
        async with study_client(tmp_path / "raw", token=token) as (client, _study):
            bare = await client.post("/api/sessions", json=session_body())
            wrong = await client.get("/api/config", headers={"X-Miracle-Token": "x" * 24})
            page = await client.get(f"/?token={token}")
            with_cookie = await client.get("/api/config")  # the page's response set the cookie
            return bare.status, wrong.status, with_cookie.status if page.status == 200 else page.status

    assert asyncio.run(run()) == (403, 403, 200)
    assert not (tmp_path / "raw" / "scenario1_keyboard").exists()


def test_foreign_host_header_is_refused_on_loopback(tmp_path: Path) -> None:
    async def run() -> int:
        async with study_client(tmp_path / "raw") as (client, _study):
            reply = await client.get("/api/config", headers={"Host": "evil.example:8765"})
            return reply.status

    assert asyncio.run(run()) == 421


def test_static_files_cannot_escape(tmp_path: Path) -> None:
    async def run() -> list[int]:
        async with study_client(tmp_path / "raw") as (client, _study):
            paths = ["/static/../server.py", "/static/%2e%2e/server.py", "/static/vendor/../../run.py"]
            return [(await client.get(p)).status for p in paths]

    assert all(400 <= s < 500 for s in asyncio.run(run()))
