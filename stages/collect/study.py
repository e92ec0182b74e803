"""The running study: live sessions (one participant each), their trials in order, and the leaderboard.

Every decision about what may be written is made here, from checked input only: a session is created for
one ppid and its folder holds only that ppid's files; trials arrive in order, once each; a nickname is
accepted once, after the last trial, and never one that holds the ppid. Non-finite numbers are refused
before anything is stored (a refused request leaves the study as it was). The leaderboard (nickname,
experiment, total score; never the ppid) lives in ``<out>/.miracle-collect/leaderboard.json``, apart from
the DeFINE session folders.
"""

from __future__ import annotations

import asyncio
import json
import math
import secrets
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from schemas.errors import InputError
from stages.collect.fly import fly_walks, logged_time
from stages.collect.plan import TrialSpec, draw_plan
from stages.collect.settings import StudySettings
from stages.collect.trial import Refused, check_trial
from stages.collect.writer import SessionWriter, allocate_session
from stages.common.io.atomic import atomic_write_json

__all__ = ["LEADERBOARD_FORMAT", "SIMULATED_FORMAT", "SIMULATED_NOTE", "LiveSession", "Study"]

LEADERBOARD_FORMAT = "miracle.collect_leaderboard/1"
SIMULATED_FORMAT = "miracle.collect_simulated/1"
#: notes.json of a session a bot played (``miracle collect --bots``); ingest drops notes, the marker file
#: ``<out>/.miracle-collect/simulated.json`` lists these sessions for whoever mixes folders.
SIMULATED_NOTE = "played by a simulated participant (miracle collect --bots), not a person"
_STATE_DIR = ".miracle-collect"
_MAX_LIVE = 256
_BOARD_SIZE = 10
_MIN_ID_IN_NICKNAME = 4


def _require_finite(name: str, value: float) -> None:
    """The server parses no NaN or infinity (server.py); this keeps a study driven directly as strict."""
    if not math.isfinite(value):
        raise Refused(400, f"{name}: {value} is not a finite number")


def _folded(text: str) -> str:
    """``text`` as the leaderboard would show it to a reader: letters and digits, case ignored."""
    return "".join(ch for ch in text.casefold() if ch.isalnum())


def _holds_id(nickname: str, ppid: str) -> bool:
    """Whether ``nickname`` is ``ppid`` (trimmed, any case, any separators) or, for ids of four letters and
    digits or more, contains it: the leaderboard never shows a participant id."""
    nick, pid = _folded(nickname), _folded(ppid)
    return nick == pid or (len(pid) >= _MIN_ID_IN_NICKNAME and pid in nick)


async def _write(fn: Callable[..., Any], *args: Any) -> Any:
    """Run a blocking write off the event loop; a failed write (disk full, read-only) is a 507."""
    try:
        return await asyncio.to_thread(fn, *args)
    except (InputError, OSError) as err:
        raise Refused(507, f"the server could not write: {str(err)[:200]}") from err


@dataclass
class LiveSession:
    """A session in progress (the server's memory; the disk holds only DeFINE's files)."""

    sid: str
    ppid: str
    writer: SessionWriter
    plan: tuple[TrialSpec, ...]
    app_time: float
    lock: asyncio.Lock = field(default_factory=asyncio.Lock)
    nickname: str | None = None
    seen: float = field(default_factory=time.monotonic)
    fly_starts: dict[int, float] = field(default_factory=dict)

    @property
    def done(self) -> int:
        """Trials written so far."""
        return len(self.writer.trials)

    @property
    def finished(self) -> bool:
        """Every trial is on disk."""
        return self.done == len(self.plan)

    @property
    def last_end(self) -> float:
        """``Time.time`` at which the latest trial ended (the session's start before the first)."""
        return self.writer.trials[-1].end_time if self.writer.trials else self.app_time


@dataclass
class Counts:
    """What the server wrote, for the closing line."""

    sessions: int = 0
    complete: int = 0
    trials: int = 0


class Study:
    """Sessions of one study under ``out``; randomness from ``seed`` (one child per session)."""

    def __init__(
        self, out: Path, settings: StudySettings, seed: np.random.SeedSequence, *, simulated: bool = False
    ) -> None:
        self.out, self.settings, self.seed, self.simulated = Path(out), settings, seed, simulated
        self.sessions: dict[str, LiveSession] = {}
        self.counts = Counts()
        self._board_lock = asyncio.Lock()  # two nicknames at once must not lose one

    def _forget_idle(self) -> None:
        """Drop sessions untouched for longer than two trials could last (closed tabs); their files stay."""
        idle = 2 * self.settings.trial_time + 600.0
        now = time.monotonic()
        for sid in [sid for sid, s in self.sessions.items() if now - s.seen > idle]:
            del self.sessions[sid]

    def _session(self, sid: str) -> LiveSession:
        live = self.sessions.get(sid)
        if live is None:
            raise Refused(404, "unknown session (the server was restarted, or the session ended)")
        return live

    async def start(self, body: dict[str, Any]) -> dict[str, Any]:
        """Create a session for ``body`` (schema-checked): its folder, its start files and its trial plan."""
        _require_finite("app_time", body["app_time"])
        self._forget_idle()
        if len([s for s in self.sessions.values() if not s.finished]) >= _MAX_LIVE:
            raise Refused(503, "too many sessions in progress")
        ppid, st = body["ppid"], self.settings
        folder, number = await _write(allocate_session, self.out, st.experiment, ppid)
        writer = SessionWriter(folder, st, ppid, number)
        await _write(writer.start, body["details"], (SIMULATED_NOTE,) if self.simulated else ())
        if self.simulated:
            await self._mark_simulated(writer.directory)
        rng = np.random.default_rng(self.seed.spawn(1)[0])
        live = LiveSession(
            secrets.token_urlsafe(18), ppid, writer, draw_plan(st, rng), float(body["app_time"])
        )
        self.sessions[live.sid] = live
        self.counts.sessions += 1
        return {
            "session": live.sid,
            "session_num": number,
            "experiment": st.experiment,
            "trials": [spec.for_page() for spec in live.plan],
        }

    def _next(self, live: LiveSession, number: int) -> TrialSpec:
        if number != live.done + 1 or number > len(live.plan):
            expected = "no more trials" if live.finished else f"trial {live.done + 1}"
            raise Refused(
                409, f"trial {number} posted, {expected} expected (the session has {len(live.plan)} trials)"
            )
        return live.plan[number - 1]

    async def fly(self, sid: str, number: int, t0: float) -> dict[str, Any]:
        """Trial ``number``'s fly walks from its first frame at ``t0`` (:mod:`stages.collect.fly`)."""
        _require_finite("t0", t0)
        live = self._session(sid)
        spec = self._next(live, number)
        start = logged_time(t0)
        if start < live.last_end:
            raise Refused(422, f"trial {number}: t0 {t0:.4f} s lies before the previous trial ended")
        if live.fly_starts.setdefault(number, start) != start:
            raise Refused(409, f"trial {number}: its fly already started at {live.fly_starts[number]:g} s")
        live.seen = time.monotonic()
        return await asyncio.to_thread(fly_walks, self.settings, live.writer.session_num, spec, start)

    async def trial(self, sid: str, number: int, body: dict[str, Any]) -> dict[str, Any]:
        """Check and write trial ``number`` of session ``sid``; the scores only when a block is complete."""
        live = self._session(sid)
        if body["ppid"] != live.ppid:
            raise Refused(409, "this session belongs to another participant: a session folder holds one ppid")
        async with live.lock:
            spec = self._next(live, number)
            record = check_trial(body, spec, self.settings, live.last_end)
            started = live.fly_starts.get(number)
            if started is not None and logged_time(record.start_time) != started:
                raise Refused(422, f"trial {number}: row 0 is not at {started:g} s, where its fly started")
            await _write(live.writer.add_trial, record)
            live.seen = time.monotonic()
        self.counts.trials += 1
        reply: dict[str, Any] = {"trial": number, "session_complete": live.finished}
        block = [r for r in live.writer.trials if r.spec.block_num == spec.block_num]
        if number == len(live.plan) or live.plan[number].block_num != spec.block_num:
            reply["block"] = {
                "block_num": spec.block_num,
                "training": spec.training,
                "scores": [r.score for r in block],
            }
        if live.finished:
            self.counts.complete += 1
            reply["total_score"] = sum(r.score for r in live.writer.trials)
        return reply

    async def nickname(self, sid: str, nickname: str) -> dict[str, Any]:
        """Put a finished session's total on the leaderboard under a self-chosen nickname (once)."""
        live = self._session(sid)
        if not live.finished:
            raise Refused(409, "the leaderboard takes a session after its last trial")
        if _holds_id(nickname, live.ppid):
            raise Refused(
                422, "the nickname holds the participant id: choose another (the id never goes on the board)"
            )
        entry = {
            "experiment": self.settings.experiment,
            "nickname": nickname,
            "score": round(sum(r.score for r in live.writer.trials)),
        }
        async with self._board_lock:
            if live.nickname is not None:
                raise Refused(409, "this session already has a nickname")
            entries = [*self._board(), entry]
            path = self.out / _STATE_DIR / "leaderboard.json"
            await _write(atomic_write_json, path, {"format": LEADERBOARD_FORMAT, "entries": entries})
        live.nickname = nickname  # only once it is on disk: a failed write can be retried
        return {"leaderboard": self.leaderboard()}

    async def _mark_simulated(self, directory: str) -> None:
        path = self.out / _STATE_DIR / "simulated.json"
        async with self._board_lock:
            try:
                known = json.loads(path.read_text(encoding="utf-8")).get("sessions", [])
            except (OSError, ValueError, AttributeError):
                known = []
            sessions = sorted({*[s for s in known if isinstance(s, str)], directory})
            await _write(atomic_write_json, path, {"format": SIMULATED_FORMAT, "sessions": sessions})

    def _board(self) -> list[dict[str, Any]]:
        path = self.out / _STATE_DIR / "leaderboard.json"
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return []
        entries = data.get("entries") if isinstance(data, dict) else None
        return [e for e in entries if isinstance(e, dict)] if isinstance(entries, list) else []

    def leaderboard(self) -> list[dict[str, Any]]:
        """The best totals of this experiment (nickname and score only)."""
        mine = [
            e
            for e in self._board()
            if e.get("experiment") == self.settings.experiment and isinstance(e.get("score"), int)
        ]
        mine.sort(key=lambda e: -e["score"])
        return [{"nickname": str(e.get("nickname", "")), "score": e["score"]} for e in mine[:_BOARD_SIZE]]
