"""``miracle --help`` and ``miracle train --help`` start-up, next to ``python -m pip --help``, in one run.

Each command is a fresh interpreter (the venv's ``python -m pipeline ...``), timed ``REPEATS`` times,
interleaved, the best wall time kept (the machine is shared). The peer is pip's own help from the same
interpreter: a well-known Python command line that also imports only what its help needs. The target is
``miracle --help`` no slower than the peer (ratio >= 1); issue 20 asked for under 0.5 s, said in the note
with the CPU seconds (user + system: what a loaded machine inflates least). A command's help also imports
its stage's config (numpy for train's). What the
helps must not import is asserted by ``tests/pipeline/test_startup.py``, not here.
"""

from __future__ import annotations

import resource
import subprocess
import sys
import time
from pathlib import Path

from bench.rows import Row

REPEATS = 7
REPO = Path(__file__).resolve().parents[1]
COMMANDS = {
    "miracle --help": [sys.executable, "-m", "pipeline", "--help"],
    "miracle train --help": [sys.executable, "-m", "pipeline", "train", "--help"],
}
PEER = [sys.executable, "-m", "pip", "--help"]


def _once(argv: list[str]) -> tuple[float, float]:
    """Wall and CPU seconds (user + system, less sensitive to a loaded machine) of one run of ``argv``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(argv, cwd=REPO, capture_output=True, check=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def run() -> list[Row]:
    best = {name: float("inf") for name in [*COMMANDS, "peer"]}
    cpu = dict(best)
    for _ in range(REPEATS):
        for name, argv in [*COMMANDS.items(), ("peer", PEER)]:
            wall, used = _once(argv)
            best[name], cpu[name] = min(best[name], wall), min(cpu[name], used)
    return [
        Row(
            bench="startup",
            metric=f"{name} wall time",
            unit="s",
            ours=best[name],
            peer_name="python -m pip --help",
            peer=best["peer"],
            higher_is_better=False,
            target=1.0 if name == "miracle --help" else None,
            note=(
                f"best of {REPEATS}; {'under' if best[name] < 0.5 else 'over'} 0.5 s; CPU {cpu[name]:.2f} s "
                f"vs {cpu['peer']:.2f} s"
            ),
        )
        for name in COMMANDS
    ]
