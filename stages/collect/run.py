"""Run the collection server: ``start`` binds it and returns the URL, ``stop`` shuts it down gracefully.

Requests in flight when it stops are finished first (every trial whose post arrived is on disk); a trial a
participant was still playing is lost, as when DeFINE is closed mid-trial. ``serve`` runs until cancelled
(Ctrl-C in ``miracle collect``).
"""

from __future__ import annotations

import asyncio
import re
import socket
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from aiohttp import web

from stages.collect.config import DEFAULT_SETTINGS, CollectConfig
from stages.collect.errors import CollectConfigError
from stages.collect.server import build_app
from stages.collect.settings import StudySettings, load_settings
from stages.collect.study import Study

__all__ = ["CollectResult", "CollectServer", "serve"]

_SHUTDOWN_S = 10.0
_MAX_CONSENT_BYTES = 64 * 1024
_WILDCARDS = ("0.0.0.0", "::", "")  # noqa: S104  (names, to print a reachable URL)


@dataclass(frozen=True)
class CollectResult:
    """What a server run wrote."""

    out: Path
    experiment: str
    sessions: int
    complete: int
    trials: int

    def summary(self) -> str:
        """One line for the terminal (an unfinished session keeps its finished trials, with their results)."""
        unfinished = self.sessions - self.complete
        left = f"; {unfinished} unfinished, their finished trials kept" if unfinished else ""
        return (
            f"collect: {self.sessions} sessions ({self.complete} complete), {self.trials} trials in "
            f"{self.out / self.experiment}{left}"
        )


def read_consent(path: Path | None) -> tuple[str, ...] | None:
    """The paragraphs of a lab's consent text (blank lines separate them), or None for the page's own."""
    if path is None:
        return None
    try:
        data = Path(path).read_bytes()
        text = data.decode("utf-8")
    except (OSError, UnicodeDecodeError) as err:
        msg = f"--consent {path}: cannot read it as UTF-8 text ({err})"
        raise CollectConfigError(msg) from err
    if len(data) > _MAX_CONSENT_BYTES:
        msg = f"--consent {path}: {len(data)} bytes; keep the consent text under {_MAX_CONSENT_BYTES} bytes"
        raise CollectConfigError(msg)
    paragraphs = tuple(" ".join(p.split()) for p in re.split(r"\n\s*\n", text) if p.strip())
    if not paragraphs:
        msg = f"--consent {path}: the file is empty"
        raise CollectConfigError(msg)
    return paragraphs


class CollectServer:
    """One study's server (``async with`` or ``start``/``stop``)."""

    def __init__(self, config: CollectConfig) -> None:
        self.config = config
        self.settings: StudySettings = load_settings(
            config.settings or DEFAULT_SETTINGS,
            scenario=config.scenario,
            environment=config.environment,
            locomotion=config.locomotion,
            scoring=config.scoring,
            trials_per_block=config.trials_per_block,
        )
        seed = np.random.SeedSequence(config.seed)
        self.study = Study(config.out, self.settings, seed, simulated=config.simulated)
        self._runner: web.AppRunner | None = None
        self.port = int(config.port or 0)

    @property
    def url(self) -> str:
        """The page's address (with the token when one is set)."""
        host = self.config.host
        if host in _WILDCARDS:  # every interface: name this machine, which other PCs can reach
            host = socket.gethostname()
        host = f"[{host}]" if ":" in host else host
        query = f"?token={self.config.token}" if self.config.token else ""
        return f"http://{host}:{self.port}/{query}"

    async def start(self) -> str:
        """Bind and serve; return the URL."""
        try:
            self.config.out.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            msg = f"--out {self.config.out}: cannot create the study folder ({err.strerror or err})"
            raise CollectConfigError(msg) from err
        app = build_app(self.study, self.config.token, read_consent(self.config.consent))
        runner = web.AppRunner(app, access_log=None, shutdown_timeout=_SHUTDOWN_S)
        await runner.setup()
        site = web.TCPSite(runner, self.config.host, self.config.port)
        try:
            await site.start()
        except OSError as err:
            await runner.cleanup()
            msg = (
                f"--host {self.config.host} --port {self.config.port}: cannot listen ({err.strerror or err})"
            )
            raise CollectConfigError(msg) from err
        server = site._server
        sockets = getattr(server, "sockets", None) or []
        if sockets:
            self.port = int(sockets[0].getsockname()[1])
        self._runner = runner
        return self.url

    async def stop(self) -> CollectResult:
        """Finish the requests in flight, close, and say what was written."""
        if self._runner is not None:
            await self._runner.cleanup()
            self._runner = None
        counts = self.study.counts
        return CollectResult(
            self.config.out, self.settings.experiment, counts.sessions, counts.complete, counts.trials
        )

    async def __aenter__(self) -> CollectServer:
        await self.start()
        return self

    async def __aexit__(self, *_exc: object) -> None:
        await self.stop()


async def serve(server: CollectServer) -> None:
    """Serve until cancelled; the caller stops the server (``finally: await server.stop()``)."""
    await server.start()
    await asyncio.Event().wait()
