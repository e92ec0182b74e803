"""Every executor returns the same results in input order; failures are retried, then reported."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from schemas.errors import ConfigError, InputError
from stages.common.runner.executor import ExecutorSpec, TaskError, map_ordered


def square(x: int) -> int:
    return x * x


def flaky(path: str) -> str:
    """Fails the first time it sees ``path`` (a marker file records the attempt), then succeeds."""
    marker = Path(path)
    if not marker.exists():
        marker.write_text("tried")
        raise OSError("transient")
    return marker.read_text()


def dies_once(path: str) -> str:
    """Kills its worker process the first time it sees ``path``: the pool breaks, the item is redone."""
    marker = Path(path)
    if not marker.exists():
        marker.write_text("died")
        os._exit(1)
    return marker.read_text()


def always_dies(_x: int) -> int:
    os._exit(1)


def always_bad(_x: int) -> int:
    raise RuntimeError("broken item")


def user_error(_x: int) -> int:
    raise InputError("raw/x.csv: bad header")


@pytest.mark.parametrize("spec", [ExecutorSpec("serial"), ExecutorSpec("local", workers=2)])
def test_results_in_input_order(spec: ExecutorSpec) -> None:
    ticks: list[int] = []
    assert map_ordered(square, range(7), spec, progress=ticks.append) == [x * x for x in range(7)]
    assert len(ticks) == 7


def test_local_matches_serial() -> None:
    items = list(range(20, 0, -1))
    assert map_ordered(square, items, ExecutorSpec("local", workers=2)) == map_ordered(
        square, items, ExecutorSpec("serial")
    )


def test_transient_failure_is_retried(tmp_path: Path) -> None:
    assert map_ordered(flaky, [str(tmp_path / "m")], ExecutorSpec("serial", retries=1)) == ["tried"]


def test_persistent_failure_names_the_item() -> None:
    with pytest.raises(TaskError, match=r"task 3 failed after 2 tries: RuntimeError: broken item"):
        map_ordered(always_bad, [3], ExecutorSpec("serial", retries=1))


def test_user_errors_are_not_retried() -> None:
    with pytest.raises(InputError, match="bad header"):
        map_ordered(user_error, [1, 2], ExecutorSpec("local", workers=2))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"kind": "spark"}, "not one of serial, local, ray"), ({"workers": 0}, "workers must be at least 1")],
)
def test_bad_spec(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        ExecutorSpec(**kwargs)  # type: ignore[arg-type]


def test_dead_worker_is_retried_in_a_fresh_pool(tmp_path: Path) -> None:
    items = [str(tmp_path / "ok1"), str(tmp_path / "m"), str(tmp_path / "ok2")]
    (tmp_path / "ok1").write_text("a")
    (tmp_path / "ok2").write_text("b")
    assert map_ordered(dies_once, items, ExecutorSpec("local", workers=2, retries=1)) == ["a", "died", "b"]


def test_worker_that_always_dies_is_reported() -> None:
    with pytest.raises(TaskError, match=r"failed after 2 tries: BrokenProcessPool"):
        map_ordered(always_dies, [1, 2], ExecutorSpec("local", workers=2, retries=1))


def which_process(item: tuple[int, int]) -> tuple[int, int]:
    x, parent = item
    if os.getpid() == parent:
        time.sleep(0.5)  # slow here, so that the pool (still starting) gets items
    return x, os.getpid()


def test_parent_works_beside_the_pool() -> None:
    """``parent_works``: results in input order, this process takes part, and so does the pool."""
    ticks: list[int] = []
    spec = ExecutorSpec("local", workers=2, parent_works=True)
    out = map_ordered(which_process, [(x, os.getpid()) for x in range(12)], spec, progress=ticks.append)
    assert [x for x, _ in out] == list(range(12)) and len(ticks) == 12
    pids = {pid for _, pid in out}
    assert os.getpid() in pids and len(pids) == 2
    assert map_ordered(square, range(12), spec) == [x * x for x in range(12)]


def dies_once_in_a_child(item: tuple[str, int]) -> str:
    """``dies_once`` in a pool process; in the process ``item[1]`` (the test's) it just answers."""
    path, parent = item
    if os.getpid() == parent:
        time.sleep(1.0)  # slow here, so that the pool (still starting) gets items
        return "parent"
    return dies_once(path)


def test_parent_works_pool_death_is_retried(tmp_path: Path) -> None:
    """A pool process that dies hands its items to fresh pools, which finish them."""
    items = [(str(tmp_path / "marker"), os.getpid())] * 6  # the first item a pool process takes kills it
    spec = ExecutorSpec("local", workers=2, retries=1, parent_works=True)
    out = map_ordered(dies_once_in_a_child, items, spec)
    assert "died" in out and "parent" in out and set(out) == {"died", "parent"}
