"""The Ray backend keeps map_ordered's contract: input order, retries, item-named failures, same bytes."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from schemas.errors import InputError
from stages.common.runner.executor import ExecutorSpec, TaskError, map_ordered
from stages.ingest import IngestConfig
from stages.ingest import run as ingest
from tests.stages.common.runner.ray_fixtures import ray_instance, tiny_raw
from tests.test_dependency_closure import FORBIDDEN, _closure

pytestmark = pytest.mark.ray
__all__ = ["ray_instance", "tiny_raw"]  # fixtures, imported for pytest


def square(x: int) -> int:
    return x * x


def _attempt(folder: str) -> int:
    """Record one attempt in ``folder``; return how many attempts there have been."""
    count = len(list(Path(folder).iterdir())) + 1
    (Path(folder) / f"try-{count}").write_text(str(os.getpid()))
    return count


def fails_once(folder: str) -> str:
    if _attempt(folder) == 1:
        raise OSError("transient")
    return "ok"


def crashes_once(folder: str) -> str:
    """The worker process dies on the first try (a node lost mid-task), then the task succeeds."""
    if _attempt(folder) == 1:
        os._exit(3)
    return "ok"


def always_bad(folder: str) -> str:
    _attempt(folder)
    raise RuntimeError(f"broken item {Path(folder).name}")


def user_error(folder: str) -> str:
    _attempt(folder)
    raise InputError("raw/x.csv: bad header")


def _folders(base: Path, n: int) -> list[str]:
    out = []
    for i in range(n):
        (base / f"item{i}").mkdir()
        out.append(str(base / f"item{i}"))
    return out


def _tries(folder: str) -> int:
    return len(list(Path(folder).iterdir()))


@pytest.mark.parametrize("workers", [1, 2])
def test_ray_results_and_progress_in_input_order(ray_instance: object, workers: int) -> None:
    ticks: list[int] = []
    items = list(range(9, -1, -1))
    got = map_ordered(square, items, ExecutorSpec("ray", workers=workers), progress=ticks.append)
    assert got == map_ordered(square, items, ExecutorSpec("serial")) == [x * x for x in items]
    assert ticks == [1] * len(items)


def test_ray_retries_an_exception_and_a_dead_worker(ray_instance: object, tmp_path: Path) -> None:
    a, b = _folders(tmp_path, 2)
    assert map_ordered(fails_once, [a], ExecutorSpec("ray", retries=1)) == ["ok"]
    assert map_ordered(crashes_once, [b], ExecutorSpec("ray", retries=1)) == ["ok"]
    assert (_tries(a), _tries(b)) == (2, 2)


def _bad_or_fine(item: str) -> str:
    """``bad|folder`` always fails; ``fine|folder`` records its attempt and succeeds."""
    kind, folder = item.split("|")
    return always_bad(folder) if kind == "bad" else str(_attempt(folder))


def test_ray_persistent_failure_names_the_item_and_stops_submitting(
    ray_instance: object, tmp_path: Path
) -> None:
    good, bad, later = _folders(tmp_path, 3)
    items = [f"fine|{good}", f"bad|{bad}", f"fine|{later}"]
    with pytest.raises(TaskError, match=r"task item1 failed after 3 tries: RuntimeError: broken item item1"):
        map_ordered(
            _bad_or_fine,
            items,
            ExecutorSpec("ray", workers=1, retries=2),
            describe=lambda item: Path(item.split("|")[1]).name,
        )
    assert (_tries(good), _tries(bad), _tries(later)) == (1, 3, 0)


def test_ray_user_error_is_raised_once_without_retry(ray_instance: object, tmp_path: Path) -> None:
    (folder,) = _folders(tmp_path, 1)
    with pytest.raises(InputError, match=r"raw/x.csv: bad header"):
        map_ordered(user_error, [folder], ExecutorSpec("ray", retries=2))
    assert _tries(folder) == 1


def test_ingest_on_ray_is_byte_identical_to_local(
    ray_instance: object, tiny_raw: Path, tmp_path: Path
) -> None:
    key = tmp_path / "key"
    key.write_text("k" * 64)
    outs = {}
    for name, executor, workers in (("local", "local", 2), ("ray1", "ray", 1), ("ray2", "ray", 2)):
        config = IngestConfig(
            raw=tiny_raw / "raw",
            out=tmp_path / name,
            key=key,
            truth=tiny_raw / "truth.json",
            executor=executor,
            workers=workers,
            progress=False,
        )
        ingest(config)
        outs[name] = {
            p.relative_to(config.out).as_posix(): p.read_bytes()
            for p in sorted(config.out.rglob("*"))
            if p.is_file() and p.name != ".lock"
        }
    assert len([p for p in outs["local"] if p.endswith(".mcap")]) == 16
    assert outs["ray1"] == outs["local"]
    assert outs["ray2"] == outs["local"]


def test_ray_extra_keeps_the_closure_pyarrow_free() -> None:
    closure = _closure("miracle-nav", {"ray"})
    assert "ray" in closure
    assert not closure & FORBIDDEN, f"the ray extra pulls {sorted(closure & FORBIDDEN)}"
