"""Ingest throughput in raw rows per second, next to a bare ``mcap`` Writer loop writing the same
already-encoded messages, in one run.

Input: a simulated study in DeFINE's format (``stages.simulate``, ``BENCH_PARTICIPANTS`` participants x
30 trials), written to a temporary folder first. *Ours* is the whole ``miracle ingest`` stage
(``stages.ingest.run``: discovery, parsing, cleaning, goal resolution, fly reconstruction, anonymisation,
JSON encoding, schema checks, MCAP writing, atomic fsynced files, manifest and report) into a fresh
folder. The *peer* reads back the messages ingest wrote and only replays them through
``mcap.writer.Writer`` (same chunk size, zstd, CRCs) into one plain file per episode (no fsync, no
rename). Both are timed five times, interleaved, and the best kept (the machine is shared); the
1-worker row's note adds the ratio of CPU seconds (``time.process_time``, all threads), which the load of
other processes disturbs less than wall time.
Targets: ingest at no less than 0.8x the bare writer's rate with one worker, and two workers never slower
than one (the third row: 2-worker rate over 1-worker rate, >= 1). Ingest writes its MCAP files through
``stages.common.io.mcap_writer.McapWriter`` (the same bytes as the peer's ``Writer``, faster per message).
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

from mcap.writer import CompressionType, Writer

import schemas
from bench.rows import Row
from stages.common.io.episode_contents import fly_channel
from stages.common.io.episode_io import CHANNELS, CHUNK_SIZE, LIBRARY, read_mcap
from stages.ingest import IngestConfig
from stages.ingest import run as ingest
from stages.simulate import SimulateConfig
from stages.simulate import run as simulate

REPEATS = 5
PARTICIPANTS = int(os.environ.get("BENCH_PARTICIPANTS", "4"))

#: Per episode: the goal number of each fly channel (format 3), then every message.
Replay = list[tuple[list[int], list[tuple[int, int, bytes]]]]


def _bare(messages: Replay, folder: Path) -> tuple[float, float]:
    """Wall and CPU seconds to write every episode's messages with a bare Writer loop."""
    folder.mkdir(parents=True, exist_ok=True)
    start, cpu = time.perf_counter(), time.process_time()
    for n, (flies, episode) in enumerate(messages):
        with (folder / f"{n}.mcap").open("wb") as handle:
            writer = Writer(
                handle, chunk_size=CHUNK_SIZE, compression=CompressionType.ZSTD, enable_data_crcs=True
            )
            writer.start(profile="", library=LIBRARY)
            ids: dict[str, int] = {}
            for topic, name, meta in (*CHANNELS, *map(fly_channel, flies)):
                if name not in ids:
                    ids[name] = writer.register_schema(name, "jsonschema", schemas.schema_bytes(name))
                writer.register_channel(topic, "json", ids[name], dict(meta))
            for channel, log_time, data in episode:
                writer.add_message(channel, log_time, data, log_time)
            writer.finish()
    return time.perf_counter() - start, time.process_time() - cpu


def _ingest(raw: Path, out: Path, key: Path, workers: int) -> tuple[float, float, int]:
    """Wall and CPU seconds (this process) of one ingest run, and its raw row count."""
    start, cpu = time.perf_counter(), time.process_time()
    result = ingest(IngestConfig(raw=raw, out=out, key=key, new_key=True, workers=workers, progress=False))
    return time.perf_counter() - start, time.process_time() - cpu, result.source_rows


def run() -> list[Row]:
    """Time ingest (1 and 2 workers) and the bare writer; return the rows."""
    with tempfile.TemporaryDirectory(prefix="bench-ingest-") as tmp:
        root = Path(tmp)
        raw, key = root / "raw", root / "secrets" / "key"
        simulate(
            SimulateConfig(out=raw, truth_out=root / "truth.json", participants=PARTICIPANTS, progress=False)
        )
        best = {1: float("inf"), 2: float("inf"), 0: float("inf")}
        cpu = {1: float("inf"), 0: float("inf")}
        rows = 0
        replay: Replay = []
        for rep in range(REPEATS):
            for workers in (1, 2):
                seconds, used, rows = _ingest(raw, root / f"ds-{rep}-{workers}", key, workers)
                best[workers] = min(best[workers], seconds)
                if workers == 1:
                    cpu[1] = min(cpu[1], used)
            if not replay:
                episodes = sorted((root / f"ds-{rep}-1" / "episodes").glob("*.mcap"))
                contents = [read_mcap(p) for p in episodes]
                replay = [
                    (
                        [int(c.metadata["goal"][4:]) for c in mcap.channels.values() if "goal" in c.metadata],
                        [(m.channel_id, m.log_time, m.data) for m in mcap.messages],
                    )
                    for mcap in contents
                ]
            seconds, used = _bare(replay, root / f"bare-{rep}")
            best[0], cpu[0] = min(best[0], seconds), min(cpu[0], used)
    peer = rows / best[0]
    name = "bare mcap Writer loop, same messages"
    note = f"{rows} rows, {len(replay)} episodes, best of {REPEATS}, load {os.getloadavg()[0]:.1f}"
    one = f"{note}; CPU-time ratio {cpu[0] / cpu[1]:.2f}"
    return [
        Row("ingest", "raw rows/s, 1 worker", "rows/s", rows / best[1], name, peer, target=0.8, note=one),
        Row("ingest", "raw rows/s, 2 workers", "rows/s", rows / best[2], name, peer, note=note),
        Row(
            "ingest",
            "raw rows/s, 2 workers vs 1",
            "rows/s",
            rows / best[2],
            "ingest with 1 worker",
            rows / best[1],
            target=1.0,
            note=f"local process pool; best of {REPEATS}",
        ),
    ]
