"""``miracle verify DATASET`` and the reader's ``python -m miracle_reader verify`` next to the plain fixity
and integrity check any lab could script, in one run.

Input: a simulated study (``BENCH_VERIFY_PARTICIPANTS`` participants x 30 trials, default 15: the demo's
450 episodes), simulated and ingested into a temporary folder first. The *peer* is ``sha256sum`` over the
same files (every episode, report and ``manifest.json``) plus the MCAP scan: the ``mcap`` package's
``StreamReader`` reading every record of every episode with its CRCs checked (what "is each file an
intact MCAP" needs). *Ours*:

- ``miracle verify`` (``stages.verify.run``): the SHA-256s, every record's CRC, every message against its
  JSON Schema, the manifest agreement, and the personal-data scan of every file name and all decoded
  text; with 1 worker, and with 2 (``--workers 2``);
- the reader's ``verify`` (``miracle_reader.verify``): the SHA-256s, every record's CRC and the fields the
  reader decodes, the manifest agreement (no schema validation, no personal-data scan).

Each is timed ``REPEATS`` times, interleaved with the peer, the best kept (the machine is shared); every
run must find nothing. The rate is episodes per second; the target is ours at no less than 0.8x the peer.
"""

from __future__ import annotations

import io
import os
import subprocess
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from mcap.stream_reader import StreamReader
from miracle_reader.verify import verify as reader_verify

from bench.dataset import simulated_dataset
from bench.rows import Row
from stages.verify import VerifyConfig
from stages.verify import run as verify

REPEATS = 3
PARTICIPANTS = int(os.environ.get("BENCH_VERIFY_PARTICIPANTS", "15"))


def _peer(dataset: Path) -> None:
    """``sha256sum`` over the dataset's files, then every MCAP record read with its CRCs checked."""
    files = sorted(str(p.relative_to(dataset)) for p in dataset.rglob("*") if p.is_file())
    subprocess.run(["sha256sum", *files], cwd=dataset, check=True, stdout=subprocess.DEVNULL)
    for path in sorted((dataset / "episodes").glob("*.mcap")):
        for _record in StreamReader(io.BytesIO(path.read_bytes()), validate_crcs=True).records:
            pass


def _pipeline(workers: int) -> Callable[[Path], None]:
    def run(dataset: Path) -> None:
        result = verify(VerifyConfig(dataset, progress=False, workers=workers))
        assert result.ok, result.findings[:3]

    return run


def _reader(dataset: Path) -> None:
    result = reader_verify(dataset)
    assert result.ok, result.findings[:3]


def _timed(fn: Callable[[Path], None], dataset: Path) -> float:
    start = time.perf_counter()
    fn(dataset)
    return time.perf_counter() - start


def run() -> list[Row]:
    """Time each verifier and the peer on the same dataset; one row each."""
    ours: dict[str, Callable[[Path], None]] = {
        "miracle verify": _pipeline(1),
        "miracle verify -w 2": _pipeline(2),
        "miracle_reader verify": _reader,
    }
    with tempfile.TemporaryDirectory(prefix="bench-verify-") as tmp:
        root = Path(tmp)
        dataset = simulated_dataset(root, PARTICIPANTS)
        episodes = len(list((dataset / "episodes").glob("*.mcap")))
        best = dict.fromkeys([*ours, "peer"], float("inf"))
        for _ in range(REPEATS):
            best["peer"] = min(best["peer"], _timed(_peer, dataset))
            for name, fn in ours.items():
                best[name] = min(best[name], _timed(fn, dataset))
    load = os.getloadavg()[0]
    return [
        Row(
            "verify",
            name,
            "ep/s",
            episodes / best[name],
            "sha256sum + mcap StreamReader (CRCs), same files",
            episodes / best["peer"],
            target=0.8,
            note=f"{episodes} episodes; ours {best[name]:.2f} s, peer {best['peer']:.2f} s; best of "
            f"{REPEATS}, load {load:.1f}",
        )
        for name in ours
    ]
