"""Run records: what ran, with which config and versions, on which inputs, for how long.

The commands whose outputs are working artifacts, ``miracle train``, ``export`` and ``validate-go1``,
leave ``<out>/run_record.json`` beside their outputs, so a result can be traced back to its inputs and
settings. The others do not: a dataset (``ingest``, ``tiers``) and a bundle (``handoff``) hold only files
their manifests list and that are safe to publish (their manifest, ``bundle.json`` and reports say how
they were made), ``simulate`` writes DeFINE's own layout, ``sweep`` keeps its plan in ``sweep.json`` and
each of its runs is a training run, and ``verify`` writes nothing.
"""

from __future__ import annotations

import dataclasses
import platform
import time
from collections.abc import Iterator
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path
from typing import Any

from pipeline import __version__
from stages.common.io.atomic import atomic_write_json

__all__ = ["record_run"]

_PACKAGES = ("numpy", "pandas", "torch", "mcap", "mujoco", "rosbags")


def _versions() -> dict[str, str]:
    found = {"python": platform.python_version(), "miracle": __version__}
    for name in _PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return found


def _jsonable(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, str | int | float | bool) or value is None:
        return value
    return repr(value)


@contextmanager
def record_run(stage: str, config: Any, out: Path) -> Iterator[dict[str, Any]]:
    """Time the block and write ``out/run_record.json``; the block may add entries to the yielded dict.

    Wall-clock times are not recorded (reruns must be byte-identical); only the duration is, in a
    separate ``run_timing.json`` that is not part of any artifact's hash. The command line is not recorded
    either: raw paths can carry participant ids. Callers pass configs whose paths are safe to publish
    (never write a run record of a config holding raw paths into a dataset).
    """
    extra: dict[str, Any] = {}
    start = time.perf_counter()
    yield extra
    record = {
        "stage": stage,
        "config": _jsonable(config),
        "versions": _versions(),
        **_jsonable(extra),
    }
    atomic_write_json(Path(out) / "run_record.json", record)
    atomic_write_json(Path(out) / "run_timing.json", {"seconds": round(time.perf_counter() - start, 3)})
