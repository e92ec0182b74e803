"""Headless Chromium driven over the Chrome DevTools Protocol (CDP), with nothing but ``websockets``.

Debian's ``chromium`` (``/usr/bin/chromium``, installed by ``make setup``) runs with the flags that work on
a build machine without a display or a sandbox; every browser gets a fresh profile folder and is killed with
it. No browser is downloaded, no network is used: pages are served from 127.0.0.1 or read from files.

    async with launch() as browser:
        page = await browser.new_page("http://127.0.0.1:8765/", width=640, height=400)
        await page.wait_for("window.miracle !== undefined")
        await page.key("ArrowUp", down=True)
        png = await page.screenshot()

:func:`screenshot_file` is the one-call form for a test that only needs a picture of a page.
"""

from __future__ import annotations

import asyncio
import base64
import contextlib
import itertools
import json
import os
import re
import shutil
import tempfile
from collections.abc import AsyncIterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import websockets

from schemas.errors import InputError

__all__ = ["Browser", "BrowserError", "Page", "chromium_path", "launch", "screenshot_file"]

CHROMIUM = "/usr/bin/chromium"
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--disable-background-timer-throttling",
    "--disable-renderer-backgrounding",
    "--disable-backgrounding-occluded-windows",
    "--mute-audio",
)
_LISTENING = re.compile(rb"DevTools listening on (ws://\S+)")
_START_TIMEOUT_S = 30.0
_CALL_TIMEOUT_S = 30.0

#: ``Input.dispatchKeyEvent`` fields for the keys the pages here use.
_KEYS: dict[str, tuple[str, int, str]] = {
    "ArrowUp": ("ArrowUp", 38, ""),
    "ArrowDown": ("ArrowDown", 40, ""),
    "ArrowLeft": ("ArrowLeft", 37, ""),
    "ArrowRight": ("ArrowRight", 39, ""),
    "Space": (" ", 32, " "),
    "Enter": ("Enter", 13, "\r"),
}


class BrowserError(InputError):
    """Chromium is missing, did not start, or a page command failed."""


def chromium_path() -> str | None:
    """Debian's Chromium if installed (``$MIRACLE_CHROMIUM`` overrides), else None."""
    candidate = os.environ.get("MIRACLE_CHROMIUM") or CHROMIUM
    return candidate if Path(candidate).is_file() else shutil.which("chromium")


@dataclass
class Page:
    """One tab, attached with its own CDP session."""

    browser: Browser
    session_id: str
    target_id: str

    async def send(self, method: str, params: dict[str, Any] | None = None) -> dict[str, Any]:
        """One CDP command on this tab."""
        return await self.browser.send(method, params, session_id=self.session_id)

    async def evaluate(self, expression: str, *, user_gesture: bool = False) -> Any:
        """The JSON value of a JavaScript expression (awaited if it is a promise); ``user_gesture``: run it
        as if the user had clicked (what a page needs to start sound, for instance)."""
        params = {
            "expression": expression,
            "returnByValue": True,
            "awaitPromise": True,
            "userGesture": user_gesture,
        }
        reply = await self.send("Runtime.evaluate", params)
        if "exceptionDetails" in reply:
            detail = reply["exceptionDetails"]
            text = detail.get("exception", {}).get("description") or detail.get("text")
            msg = f"page script failed: {str(text)[:300]}"
            raise BrowserError(msg)
        return reply.get("result", {}).get("value")

    async def wait_for(self, expression: str, timeout_s: float = 30.0, poll_s: float = 0.05) -> Any:
        """Poll ``expression`` until it is truthy; return its value."""
        loop = asyncio.get_running_loop()
        deadline = loop.time() + timeout_s
        while True:
            value = await self.evaluate(expression)
            if value:
                return value
            if loop.time() > deadline:
                msg = f"page: {expression!r} still false after {timeout_s:g} s"
                raise BrowserError(msg)
            await asyncio.sleep(poll_s)

    async def key(self, name: str, *, down: bool) -> None:
        """Press (``down``) or release a key, as a keyboard does."""
        key, code, text = _KEYS[name]
        params: dict[str, Any] = {
            "type": ("keyDown" if text else "rawKeyDown") if down else "keyUp",
            "key": key,
            "code": name,
            "windowsVirtualKeyCode": code,
            "nativeVirtualKeyCode": code,
        }
        if down and text:
            params["text"] = text
        await self.send("Input.dispatchKeyEvent", params)

    async def tap(self, name: str) -> None:
        """Press and release a key."""
        await self.key(name, down=True)
        await self.key(name, down=False)

    async def screenshot(self) -> bytes:
        """A PNG of the tab's viewport."""
        reply = await self.send("Page.captureScreenshot", {"format": "png"})
        return base64.b64decode(reply["data"])

    async def close(self) -> None:
        """Close the tab."""
        await self.browser.send("Target.closeTarget", {"targetId": self.target_id})


class Browser:
    """A running headless Chromium and its CDP connection (use :func:`launch`)."""

    def __init__(self, process: asyncio.subprocess.Process, socket: Any, profile: Path) -> None:
        self.process, self.socket, self.profile = process, socket, profile
        self._ids = itertools.count(1)
        self._pending: dict[int, asyncio.Future[dict[str, Any]]] = {}
        self._reader = asyncio.create_task(self._read())

    async def _read(self) -> None:
        try:
            async for raw in self.socket:
                message = json.loads(raw)
                future = self._pending.pop(message.get("id", -1), None)
                if future is not None and not future.done():
                    future.set_result(message)
        except websockets.ConnectionClosed:
            pass
        for future in self._pending.values():
            if not future.done():
                future.set_exception(BrowserError("Chromium closed the DevTools connection"))

    async def send(
        self, method: str, params: dict[str, Any] | None = None, *, session_id: str | None = None
    ) -> dict[str, Any]:
        """One CDP command; raise :class:`BrowserError` on a protocol error."""
        ident = next(self._ids)
        message: dict[str, Any] = {"id": ident, "method": method, "params": params or {}}
        if session_id is not None:
            message["sessionId"] = session_id
        future: asyncio.Future[dict[str, Any]] = asyncio.get_running_loop().create_future()
        self._pending[ident] = future
        try:
            await self.socket.send(json.dumps(message))
            reply = await asyncio.wait_for(future, _CALL_TIMEOUT_S)
        except TimeoutError as err:
            msg = f"Chromium did not answer {method} within {_CALL_TIMEOUT_S:g} s"
            raise BrowserError(msg) from err
        except websockets.ConnectionClosed as err:
            msg = f"Chromium closed the DevTools connection during {method}"
            raise BrowserError(msg) from err
        finally:
            self._pending.pop(ident, None)
        if "error" in reply:
            msg = f"{method}: {reply['error'].get('message', reply['error'])}"
            raise BrowserError(msg)
        result: dict[str, Any] = reply.get("result", {})
        return result

    async def new_page(self, url: str, *, width: int = 800, height: int = 500) -> Page:
        """Open ``url`` in a new tab of its own browser context (no shared cookies) at the given size."""
        context = await self.send("Target.createBrowserContext", {"disposeOnDetach": True})
        target = await self.send(
            "Target.createTarget",
            {
                "url": "about:blank",
                "browserContextId": context["browserContextId"],
                "width": width,
                "height": height,
            },
        )
        attached = await self.send("Target.attachToTarget", {"targetId": target["targetId"], "flatten": True})
        page = Page(self, attached["sessionId"], target["targetId"])
        await page.send("Page.enable")
        # every tab behaves as the focused window (tabs in the background would lose key state on blur)
        await page.send("Emulation.setFocusEmulationEnabled", {"enabled": True})
        await page.send(
            "Emulation.setDeviceMetricsOverride",
            {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
        )
        await page.send("Page.navigate", {"url": url})
        return page

    async def close(self) -> None:
        """Close the connection, end Chromium, remove its profile."""
        with contextlib.suppress(Exception):
            await self.socket.close()
        self._reader.cancel()
        if self.process.returncode is None:
            self.process.terminate()
            try:
                await asyncio.wait_for(self.process.wait(), 5.0)
            except TimeoutError:
                self.process.kill()
                await self.process.wait()
        shutil.rmtree(self.profile, ignore_errors=True)


async def _devtools_url(process: asyncio.subprocess.Process) -> str:
    assert process.stderr is not None
    while True:
        line = await process.stderr.readline()
        if not line:
            msg = f"Chromium exited (status {await process.wait()}) before opening DevTools"
            raise BrowserError(msg)
        match = _LISTENING.search(line)
        if match:
            return match.group(1).decode()


async def _drain(stream: asyncio.StreamReader | None) -> None:
    while stream is not None and await stream.readline():
        pass


@contextlib.asynccontextmanager
async def launch(executable: str | None = None) -> AsyncIterator[Browser]:
    """Start headless Chromium with a fresh profile; close it and remove the profile on exit."""
    exe = executable or chromium_path()
    if exe is None:
        msg = "Chromium not found: install Debian's chromium (`make setup` does) or set MIRACLE_CHROMIUM"
        raise BrowserError(msg)
    profile = Path(tempfile.mkdtemp(prefix="miracle-chromium-"))
    args = [*FLAGS, f"--user-data-dir={profile}", "--remote-debugging-port=0", "about:blank"]
    process = await asyncio.create_subprocess_exec(
        exe,
        *args,
        stdin=asyncio.subprocess.DEVNULL,
        stdout=asyncio.subprocess.DEVNULL,
        stderr=asyncio.subprocess.PIPE,
    )
    browser: Browser | None = None
    drain: asyncio.Task[None] | None = None
    try:
        url = await asyncio.wait_for(_devtools_url(process), _START_TIMEOUT_S)
        drain = asyncio.create_task(_drain(process.stderr))
        socket = await websockets.connect(url, max_size=64 * 2**20, ping_interval=None)
        browser = Browser(process, socket, profile)
        yield browser
    finally:
        if browser is not None:
            await browser.close()
        elif process.returncode is None:
            process.kill()
            await process.wait()
        if drain is not None:
            drain.cancel()
        shutil.rmtree(profile, ignore_errors=True)


def screenshot_file(
    url: str, out: Path, *, width: int = 800, height: int = 500, wait_js: str | None = None
) -> Path:
    """Open ``url`` in headless Chromium, wait for ``wait_js`` (or the load event), write a PNG to ``out``."""

    async def shoot() -> bytes:
        async with launch() as browser:
            page = await browser.new_page(url, width=width, height=height)
            await page.wait_for(wait_js or "document.readyState === 'complete'")
            return await page.screenshot()

    Path(out).write_bytes(asyncio.run(shoot()))
    return Path(out)
