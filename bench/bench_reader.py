"""Loading every episode into pandas with the reader, next to a bare ``mcap`` + ``json`` loop building the
same frame, in one run.

Input: a simulated study (``BENCH_READER_PARTICIPANTS`` participants x 30 trials, default 15: the demo's
450 episodes), simulated and ingested into a temporary folder first. *Ours* is
``miracle_reader.open_dataset(DATASET).frames()``: every episode's SHA-256 checked against the manifest,
the MCAP CRCs, channels, timing and fields checked, one DataFrame of every frame with the raw DeFINE
columns, the reconstructed flag and the episode's tags. The *peer* does only what any lab would write
with the ``mcap`` package: ``make_reader(f).iter_messages()`` (in file order, its fastest mode),
``json.loads`` of every message, and the
same columns built from the decoded dicts (no hash, no check), then one ``pd.concat``. Both are timed
``REPEATS`` times, interleaved, the best kept (the machine is shared); the two frames are compared first,
so the peer builds exactly what ours does. The target is ours at no less than 0.8x the peer's rate.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from mcap.reader import make_reader
from miracle_reader import open_dataset

from bench.dataset import simulated_dataset
from bench.rows import Row

REPEATS = 3
PARTICIPANTS = int(os.environ.get("BENCH_READER_PARTICIPANTS", "15"))


def _bare_episode(path: Path, entry: dict[str, Any]) -> pd.DataFrame:
    """One episode's frame from a plain mcap + json loop (what the reader's frame holds)."""
    by_topic: dict[str, list[tuple[int, Any]]] = {}
    with path.open("rb") as handle:
        # file order (each channel's messages are in time order already): the reader's fastest mode
        for _schema, channel, message in make_reader(handle).iter_messages(log_time_order=False):
            by_topic.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
    poses, raws = by_topic["/participant/pose"], by_topic["/participant/raw"]
    stimulus = {ns: m["pose"]["position"] for ns, m in by_topic.get("/stimulus/pose", [])}
    n = len(poses)
    yaw = np.array(
        [2.0 * np.arctan2(m["pose"]["orientation"]["z"], m["pose"]["orientation"]["w"]) for _, m in poses]
    )
    columns: dict[str, Any] = {
        "t": np.array([ns for ns, _ in poses]) / 1e9,
        "x": [m["pose"]["position"]["x"] for _, m in poses],
        "y": [m["pose"]["position"]["y"] for _, m in poses],
        "yaw": np.arctan2(np.sin(yaw), np.cos(yaw)),
        "stimulus_x": [stimulus[ns]["x"] if ns in stimulus else np.nan for ns, _ in poses],
        "stimulus_y": [stimulus[ns]["y"] if ns in stimulus else np.nan for ns, _ in poses],
        "stimulus_reconstructed": [ns in stimulus for ns, _ in poses],
        "row_index": [m["row_index"] for _, m in raws],
    }
    for name in raws[0][1]["fields"]:
        columns[f"raw_{name}"] = [m["fields"][name] for _, m in raws]
    columns["repaired"] = [",".join(m["repaired"]) for _, m in raws]
    columns["episode_id"] = [Path(entry["path"]).stem] * n
    columns["participant"] = [entry["participant"]] * n
    columns["block"] = [entry["block_name"]] * n
    columns["tier"] = [entry["tier"]] * n
    return pd.DataFrame(columns)


def _bare(dataset: Path) -> pd.DataFrame:
    manifest = json.loads((dataset / "manifest.json").read_text())
    return pd.concat([_bare_episode(dataset / e["path"], e) for e in manifest["episodes"]], ignore_index=True)


def _ours(dataset: Path) -> pd.DataFrame:
    return open_dataset(dataset).frames()


def _timed(fn: Any, dataset: Path) -> tuple[float, pd.DataFrame]:
    start = time.perf_counter()
    frame = fn(dataset)
    return time.perf_counter() - start, frame


def run() -> list[Row]:
    """Time the reader and the bare loop on the same dataset; return the row."""
    with tempfile.TemporaryDirectory(prefix="bench-reader-") as tmp:
        root = Path(tmp)
        dataset = simulated_dataset(root, PARTICIPANTS)
        _, ours = _timed(_ours, dataset)
        _, peer = _timed(_bare, dataset)
        pd.testing.assert_frame_equal(ours, peer, check_dtype=False, atol=1e-12)  # the same frame
        best = {"ours": float("inf"), "peer": float("inf")}
        for _ in range(REPEATS):
            best["ours"] = min(best["ours"], _timed(_ours, dataset)[0])
            best["peer"] = min(best["peer"], _timed(_bare, dataset)[0])
        episodes = int(ours["episode_id"].nunique())
    note = (
        f"{episodes} episodes, {len(ours):,} frames; ours {best['ours']:.2f} s, peer {best['peer']:.2f} s; "
        f"best of {REPEATS}, load {os.getloadavg()[0]:.1f}"
    )
    return [
        Row(
            "reader",
            "episodes into pandas per s",
            "ep/s",
            episodes / best["ours"],
            "bare mcap + json loop, same frame",
            episodes / best["peer"],
            target=0.8,
            note=note,
        )
    ]
