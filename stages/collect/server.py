"""The web server: the page, its assets, and the API that checks everything the page posts.

Every POST must be ``application/json`` (a cross-site form cannot send it without a CORS preflight, which is
never granted), fit its route's size limit (413), parse (400), match its schema in ``schemas/`` (422), and
pass the study's checks (404/409/422). A refused request writes nothing and gets ``{"error": reason}``.
On the loopback the ``Host`` header must name the loopback (no DNS rebinding); with a token every request
needs it (``?token=`` on the page's URL sets an HttpOnly cookie; or the ``X-Miracle-Token`` header).
"""

from __future__ import annotations

import hmac
import json
import math
import time
from collections.abc import Awaitable, Callable
from pathlib import Path
from typing import Any

from aiohttp import web

import schemas
from stages.collect.study import Study
from stages.collect.trial import Refused

__all__ = ["STATIC", "build_app"]

STATIC = Path(__file__).resolve().parent / "static"
_TOKEN_COOKIE = "miracle_token"  # noqa: S105  (the cookie's name)
_LOOPBACK_NAMES = ("127.0.0.1", "localhost", "::1", "[::1]")
_SESSION_LIMIT = 16 * 1024
_NICKNAME_LIMIT = 1024
_BYTES_PER_FRAME = 64
_MAX_HZ = 500
_FORM = {
    "genders": ["Female", "Male", "Non-binary", "Other", ""],
    "degrees": ["None", "High school", "Bachelor's", "Master's", "PhD", "Other", ""],
}
_CSP = "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data:; connect-src 'self'"

Handler = Callable[[web.Request], Awaitable[web.StreamResponse]]
Middleware = Callable[[web.Request, Handler], Awaitable[web.StreamResponse]]


def trial_limit(trial_time: float) -> int:
    """The largest trial post accepted: every frame at 500 Hz for the whole time limit."""
    return max(1 << 20, int(trial_time * _MAX_HZ * _BYTES_PER_FRAME))


def _refuse(status: int, reason: str) -> web.Response:
    return web.json_response({"error": reason}, status=status)


def _finite(text: str) -> float:
    """``json``'s float parser, refusing what JSON has no number for (``1e999`` is inf in Python)."""
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"{text[:40]} is not a finite number")
    return value


def _integer(text: str) -> int:
    """``json``'s int parser, refusing an integer no float can hold (every number ends up a float)."""
    value = int(text)
    try:
        float(value)
    except OverflowError as err:
        raise ValueError(f"{text[:20]}... is not a finite number") from err
    return value


def _no_constant(name: str) -> float:
    """``json`` reads ``NaN``, ``Infinity`` and ``-Infinity``, which are not JSON: refuse them."""
    raise ValueError(f"{name} is not a finite number")


async def _json_body(request: web.Request, limit: int, schema: str) -> dict[str, Any]:
    if request.content_type != "application/json":
        raise Refused(415, "send the body as application/json")
    if request.content_length is not None and request.content_length > limit:
        raise Refused(413, f"body of {request.content_length} bytes exceeds {limit}")
    data = await request.read()
    if len(data) > limit:
        raise Refused(413, f"body of {len(data)} bytes exceeds {limit}")
    try:
        body = json.loads(
            data.decode("utf-8"), parse_float=_finite, parse_int=_integer, parse_constant=_no_constant
        )
    except (UnicodeDecodeError, ValueError, RecursionError) as err:
        raise Refused(400, f"body is not JSON: {str(err)[:120]}") from err
    try:
        schemas.validate(schema, body, "body")
    except schemas.SchemaError as err:
        raise Refused(422, str(err)) from err
    if not isinstance(body, dict):
        raise Refused(422, "body must be a JSON object")
    return body


def _guard(token: str | None) -> Middleware:
    @web.middleware
    async def guard(request: web.Request, handler: Handler) -> web.StreamResponse:
        fresh = False
        if token is None:
            if request.url.host not in _LOOPBACK_NAMES:
                return _refuse(421, "this server answers only to 127.0.0.1 or localhost")
        else:
            given = request.cookies.get(_TOKEN_COOKIE) or request.headers.get("X-Miracle-Token")
            if given is None and request.path == "/":
                given, fresh = request.query.get("token"), True
            if given is None or not hmac.compare_digest(given.encode(), token.encode()):
                return _refuse(403, "open the URL with the token that miracle collect printed")
        try:
            response = await handler(request)
        except Refused as err:
            response = _refuse(err.status, err.reason)
        except web.HTTPRequestEntityTooLarge:
            response = _refuse(413, "body too large")
        if fresh and token is not None:
            response.set_cookie(_TOKEN_COOKIE, token, httponly=True, samesite="Strict")
        response.headers["Content-Security-Policy"] = _CSP
        response.headers["X-Content-Type-Options"] = "nosniff"
        response.headers["Cache-Control"] = "no-store"
        return response

    return guard


def _trial_number(request: web.Request) -> int:
    number = request.match_info["n"]
    if not number.isascii() or not number.isdigit() or not 1 <= int(number) <= 100_000:
        raise Refused(404, "trial numbers are 1, 2, ...")
    return int(number)


def _suggested_ppid() -> str:
    """DeFINE's participant id style: ``P_`` + the local date and time (yymmddHHMMSS)."""
    return "P_" + time.strftime("%y%m%d%H%M%S", time.localtime())


def build_app(study: Study, token: str | None, consent: tuple[str, ...] | None = None) -> web.Application:
    """The aiohttp application serving one study (``consent``: the lab's paragraphs instead of the page's)."""
    limit = trial_limit(study.settings.trial_time)
    app = web.Application(middlewares=[_guard(token)], client_max_size=limit + 1024)  # type: ignore[list-item]

    async def index(_request: web.Request) -> web.StreamResponse:
        return web.FileResponse(STATIC / "index.html")

    async def config(_request: web.Request) -> web.Response:
        page = study.settings.page_config()
        extra = {"form": _FORM, "ppid": _suggested_ppid(), "consent": list(consent) if consent else None}
        return web.json_response({**page, **extra})

    async def start(request: web.Request) -> web.Response:
        body = await _json_body(request, _SESSION_LIMIT, "miracle.collect_session")
        return web.json_response(await study.start(body), status=201)

    async def trial(request: web.Request) -> web.Response:
        number = _trial_number(request)
        body = await _json_body(request, limit, "miracle.collect_trial")
        return web.json_response(await study.trial(request.match_info["sid"], number, body), status=201)

    async def fly(request: web.Request) -> web.Response:
        body = await _json_body(request, _NICKNAME_LIMIT, "miracle.collect_fly")
        walks = await study.fly(request.match_info["sid"], _trial_number(request), float(body["t0"]))
        return web.json_response(walks)

    async def nickname(request: web.Request) -> web.Response:
        body = await _json_body(request, _NICKNAME_LIMIT, "miracle.collect_nickname")
        return web.json_response(await study.nickname(request.match_info["sid"], body["nickname"]))

    async def leaderboard(_request: web.Request) -> web.Response:
        return web.json_response({"leaderboard": study.leaderboard()})

    app.router.add_get("/", index)
    app.router.add_get("/api/config", config)
    app.router.add_post("/api/sessions", start)
    app.router.add_post("/api/sessions/{sid}/trials/{n}", trial)
    app.router.add_post("/api/sessions/{sid}/trials/{n}/fly", fly)
    app.router.add_post("/api/sessions/{sid}/nickname", nickname)
    app.router.add_get("/api/leaderboard", leaderboard)
    app.router.add_static("/static/", STATIC, follow_symlinks=False, show_index=False)
    return app
