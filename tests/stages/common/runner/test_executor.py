"""Every executor returns the same results in input order; failures are retried, then reported."""

from __future__ import annotations

import os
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
