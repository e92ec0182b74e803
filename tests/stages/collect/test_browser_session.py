"""A bot plays the real page in headless Chromium; what the server wrote ingests with every row and goal.

One session of 2 trials per block (about half a minute): the bot opens the page, fills in consent and
details, reads the messages, presses the arrow keys as the simulator's participant decides from what the
page shows, and ends each trial with Space. The screenshot of its first trial must show the room.
"""

from __future__ import annotations

import asyncio
import csv
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from stages.collect import CollectConfig, CollectServer
from stages.collect.study import SIMULATED_NOTE
from stages.common.browser import chromium_path
from stages.ingest import IngestConfig
from stages.ingest import run as ingest
from stages.simulate.browser_bot import BotConfig, BotResult, play


@dataclass(frozen=True)
class Played:
    raw: Path
    dataset: Path
    bots: BotResult


def _play(root: Path) -> Played:
    if chromium_path() is None:
        if os.environ.get("CI"):
            pytest.fail("Chromium missing in CI: `make setup` installs Debian's chromium")
        pytest.skip("Debian's chromium is not installed (make setup installs it)")
    raw = root / "raw"

    async def session() -> BotResult:
        config = CollectConfig(out=raw, port=0, trials_per_block=2, seed=11, simulated=True)
        server = CollectServer(config)
        await server.start()
        try:
            return await play(BotConfig(url=server.url, bots=1, seed=4, screenshots=root / "shots"))
        finally:
            await server.stop()

    bots = asyncio.run(session())
    dataset = root / "dataset"
    ingest(IngestConfig(raw=raw, out=dataset, key=root / "k.key", new_key=True, progress=False))
    return Played(raw, dataset, bots)


def _check_trials(played: Played) -> None:
    assert played.bots.sessions == 1 and played.bots.trials == 4
    (folder,) = (played.raw / "scenario1_keyboard").glob("*/S001")
    # a bot's session says so: in its notes (which ingest drops) and in the marker beside the sessions
    assert json.loads((folder / "notes.json").read_text())["notes"] == [SIMULATED_NOTE]
    marker = json.loads((played.raw / ".miracle-collect" / "simulated.json").read_text())
    assert marker["sessions"] == [str(folder.relative_to(played.raw))]
    rows = list(csv.DictReader((folder / "trial_results.csv").open()))
    assert [(r["block_num"], r["trial_num_in_block"]) for r in rows] == [
        ("1", "1"),
        ("1", "2"),
        ("2", "1"),
        ("2", "2"),
    ]
    speeds, turn_rates = [], []
    for row in rows:
        movement = (folder / row["player_movement_filename"]).read_text().splitlines()
        assert len(movement) > 30  # one row per rendered frame over seconds of walking
        assert float(row["path_length"]) > 1.0  # the keys moved the body
        assert float(row["time"]) < 120.0, row  # no bot stands still until the time limit
        t, x, z, yaw = np.array([line.split(",")[:4] for line in movement[1:]], dtype=float).T
        ahead = np.searchsorted(t, t + 0.5)  # speed over half-second windows
        i = np.nonzero(ahead < t.size)[0]
        speeds.append(np.max(np.hypot(x[ahead[i]] - x[i], z[ahead[i]] - z[i]) / (t[ahead[i]] - t[i])))
        turn_rates.append(np.max(np.abs((np.diff(yaw) + 180) % 360 - 180) / np.diff(t)))
    # DeFINE's keyboard locomotion: at most (and, held long enough, exactly) 2 m/s and 85 degrees per second
    assert 1.95 < max(speeds) <= 2.001, speeds
    assert 60.0 < max(turn_rates) <= 85.01, turn_rates


def _check_ingest(played: Played) -> None:
    manifest = json.loads((played.dataset / "manifest.json").read_text())
    report = json.loads((played.dataset / "reports" / "ingest_report.json").read_text())
    assert manifest["counts"]["episodes"] == 4 and manifest["rejected"] == []
    assert report["rows"]["kept"] == report["rows"]["source"] > 100
    assert not report["rows"]["dropped"] and not report["rows"]["repaired"]
    test_block = [e for e in manifest["episodes"] if e["block_name"] == "test"]
    assert len(test_block) == 2
    assert report["goal_resolution"] == {"distance_match": 4}, report["goal_resolution"]


def _shares(shot: Path) -> dict[str, np.ndarray]:
    pixels = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return {
        "sky": (b > r + 40) & (b > 180),
        "wall": (abs(r - g) < 14) & (abs(g - b) < 14) & (r > 90) & (r < 245),
        "floor": (r > g) & (g > b) & (r - b > 25) & (r > 120),
        "ground": (g > r + 15) & (g > b + 30),  # the grass beyond the room, seen once the walls are gone
        "red": r,
    }


def _check_screenshots(played: Played) -> None:
    """Training: sky above, walls, the checkered floor below; test block: the walls are gone."""
    training, test = played.bots.screenshots
    assert (training.name, test.name) == ("bot01_block1.png", "bot01_block2.png")
    px = _shares(training)
    shares = {k: float(v.mean()) for k, v in px.items() if k != "red"}
    assert shares["sky"] > 0.05 and shares["wall"] > 0.1 and shares["floor"] > 0.1, shares
    third = px["sky"].shape[0] // 3
    assert px["sky"][:third].mean() > 3 * px["sky"][-third:].mean()  # the sky is above
    assert px["floor"][-third:].mean() > 3 * px["floor"][:third].mean()  # the floor is below
    tones = px["red"][px["floor"]]
    assert np.percentile(tones, 90) - np.percentile(tones, 10) > 10  # the checker pattern, not a flat fill
    open_room = {k: float(v.mean()) for k, v in _shares(test).items() if k != "red"}
    assert open_room["wall"] < 0.02 and open_room["ground"] > 0.02 and open_room["floor"] > 0.1, open_room


@pytest.mark.slow
def test_a_bot_session_in_chromium_ingests_and_shows_the_room(tmp_path: Path) -> None:
    """One browser session checked three ways (one test, so parallel workers never play it twice)."""
    played = _play(tmp_path)
    _check_trials(played)
    _check_ingest(played)
    _check_screenshots(played)
