"""Ingest wall time on this machine with 1 and 2 workers, on the local process pool and on Ray, in one run.

The default simulated study (15 participants x 30 trials) is ingested four times into separate folders:
``local`` with 1 worker (in-process: the baseline), ``local`` with 2 worker processes, and Ray tasks with
at most 1 and 2 in flight on a local Ray instance of 2 CPUs. Each row's ratio is the speed-up over the
baseline (higher is better); Ray's start-up is timed apart and left out of its rows (a cluster is started
once, not per run), and a small ingest warms this process up first. The four datasets must be
byte-identical: the bench fails otherwise. One timing each: on a busy machine, read the ratios loosely.
"""

from __future__ import annotations

import logging
import tempfile
import time
from pathlib import Path

from bench.rows import Row
from stages.ingest import IngestConfig
from stages.ingest import run as ingest
from stages.simulate import SimulateConfig
from stages.simulate import run as simulate

__all__ = ["run"]

CASES = (("local", 1), ("local", 2), ("ray", 1), ("ray", 2))


def _files(folder: Path) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name != ".lock"
    }


def _start_ray(cpus: int) -> float | None:
    """Seconds to start a local Ray instance, or None where the ray extra is missing."""
    try:
        import ray  # noqa: PLC0415 - optional extra
    except ImportError:
        return None
    t0 = time.perf_counter()
    if not ray.is_initialized():
        ray.init(num_cpus=cpus, include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING)
    return time.perf_counter() - t0


def _warm_up(base: Path) -> None:
    """A small ingest in this process first, so the baseline does not pay for first imports and caches."""
    small = simulate(
        SimulateConfig(out=base / "warm", truth_out=base / "warm.json", participants=3, progress=False)
    )
    ingest(
        IngestConfig(
            raw=small.out, out=base / "warm-out", key=base / "key", executor="serial", progress=False
        )
    )


def run() -> list[Row]:
    with tempfile.TemporaryDirectory(prefix="bench-ingest-scale-") as tmp:
        base = Path(tmp)
        study = simulate(SimulateConfig(out=base / "raw", truth_out=base / "truth.json", progress=False))
        (base / "key").write_text("b" * 64)
        _warm_up(base)
        ray_start = _start_ray(cpus=2)
        seconds: dict[tuple[str, int], float] = {}
        outputs: dict[tuple[str, int], dict[str, bytes]] = {}
        for executor, workers in CASES:
            if executor == "ray" and ray_start is None:
                continue
            out = base / f"{executor}-{workers}"
            config = IngestConfig(
                raw=study.out,
                out=out,
                key=base / "key",
                truth=study.truth_out,
                executor=executor,
                workers=workers,
                progress=False,
            )
            t0 = time.perf_counter()
            result = ingest(config)
            seconds[executor, workers] = time.perf_counter() - t0
            outputs[executor, workers] = _files(out)
            print(f"ingest {executor} x{workers}: {seconds[executor, workers]:.1f} s, {result.episodes} ep")
    reference = outputs["local", 1]
    differ = [f"{e} x{w}" for (e, w), files in outputs.items() if files != reference]
    if differ:
        raise SystemExit(f"bench ingest_scale: output of {', '.join(differ)} differs from local x1")
    base_s = seconds["local", 1]
    episodes = sum(1 for name in reference if name.endswith(".mcap"))
    rows = []
    for (executor, workers), secs in seconds.items():
        note = f"{episodes} episodes, byte-identical to local x1"
        if executor == "ray":
            note += f"; Ray start-up {ray_start:.1f} s not included"
        rows.append(
            Row(
                bench="ingest_scale",
                metric=f"ingest wall, {executor} x{workers}",
                unit="s",
                ours=secs,
                peer_name="local x1 (in-process)",
                peer=base_s,
                higher_is_better=False,
                note=note,
            )
        )
    if ray_start is None:
        rows.append(
            Row(
                "ingest_scale", "ray rows skipped", "-", 0.0, "pip install '.[ray]'", 0.0, note="no ray extra"
            )
        )
    return rows
