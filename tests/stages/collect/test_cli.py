"""``miracle collect`` as a user runs it: the printed URL serves; Ctrl-C stops, finished trials on disk."""

from __future__ import annotations

import asyncio
import json
import re
import signal
import subprocess
import sys
import urllib.request
from pathlib import Path
from typing import Any

import pytest

from pipeline.cli import main
from stages.collect import CollectConfig, CollectServer
from stages.collect.errors import CollectConfigError
from stages.collect.run import read_consent
from tests.stages.collect.helpers import session_body, walk

REPO = Path(__file__).resolve().parents[3]


def _post(url: str, body: dict[str, Any]) -> dict[str, Any]:
    request = urllib.request.Request(
        url, data=json.dumps(body).encode(), headers={"Content-Type": "application/json"}, method="POST"
    )
    with urllib.request.urlopen(request, timeout=10) as reply:
        result: dict[str, Any] = json.loads(reply.read())
        return result


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@pytest.mark.parametrize(
    ("stop", "started_ignoring"),
    [(signal.SIGINT, False), (signal.SIGTERM, False), (signal.SIGINT, True)],
    ids=["ctrl-c", "sigterm", "ctrl-c-from-a-background-job"],
)
def test_ctrl_c_or_sigterm_stops_cleanly_with_finished_trials_on_disk(
    tmp_path: Path, stop: signal.Signals, started_ignoring: bool
) -> None:
    """Ctrl-C and SIGTERM (a service manager, `kill`) stop it alike: the same closing lines, exit 0; also
    when it was started with SIGINT ignored (a shell's background job, a test runner's worker), where
    Python installs no KeyboardInterrupt and only the server's own handler can stop it."""
    raw = tmp_path / "raw"
    command = [sys.executable, "-m", "pipeline", "collect", "--out", str(raw), "--port", "0"]
    proc = subprocess.Popen(
        [*command, "--trials-per-block", "2", "--seed", "3"],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_ignore_sigint if started_ignoring else None,  # noqa: PLW1509 - one call, no threads
    )
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        match = re.search(r"open (http://127\.0\.0\.1:\d+/) in a browser", line)
        assert match, line
        url = match.group(1)
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200 and b'src="/static/app.js"' in page.read()
        session = _post(url + "api/sessions", session_body("P_240303101010"))
        spec = session["trials"][0]
        trial = {"ppid": "P_240303101010", **walk(spec, (3.0, -4.0), 13.0)}
        assert _post(f"{url}api/sessions/{session['session']}/trials/1", trial)["trial"] == 1
        proc.send_signal(stop)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert "1 sessions (0 complete), 1 trials" in out and "1 unfinished, their finished trials kept" in out
    assert err.strip() == "collect: stopped"
    folder = raw / "scenario1_keyboard" / "P_240303101010" / "S001"
    assert (folder / "player_movement_T001.csv").is_file() and (folder / "trial_results.csv").is_file()
    assert not list(raw.rglob(".tmp-*"))


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--host", "0.0.0.0"], "needs --token"),
        (["--host", "0.0.0.0", "--token", "short"], "at least 16"),
        (["--locomotion", "walking"], "keyboard"),
        (["--scenario", "../../etc/passwd"], "not a path"),
        (["--scenario", "scenario9"], "scenario9.json: cannot read"),
        (["--trials-per-block", "0"], "between 1 and 1000"),
    ],
)
def test_bad_options_are_one_line_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    assert main(["collect", "--out", str(tmp_path / "raw"), "--port", "0", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def test_a_lab_consent_text_replaces_the_page_text(tmp_path: Path) -> None:
    consent = tmp_path / "consent.txt"
    consent.write_text("Study 42 of the Lab.\nApproved by board X.\n\n  \nYou may stop at any time.\n")
    paragraphs = read_consent(consent)
    assert paragraphs == ("Study 42 of the Lab. Approved by board X.", "You may stop at any time.")

    async def run() -> dict[str, Any]:
        server = CollectServer(CollectConfig(out=tmp_path / "raw", port=0, consent=consent))
        url = await server.start()
        try:
            return await asyncio.to_thread(_get_json, url + "api/config")
        finally:
            await server.stop()

    assert asyncio.run(run())["consent"] == list(paragraphs)
    (tmp_path / "empty.txt").write_text("\n\n")
    with pytest.raises(CollectConfigError, match="empty"):
        read_consent(tmp_path / "empty.txt")


def _get_json(url: str) -> dict[str, Any]:
    with urllib.request.urlopen(url, timeout=10) as reply:
        result: dict[str, Any] = json.loads(reply.read())
        return result
