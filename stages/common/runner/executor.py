"""Map a pure function over work items on this machine or on Ray, with the same results either way.

``map_ordered(fn, items, ExecutorSpec(...))`` returns ``[fn(x) for x in items]`` in input order whatever the
backend and the number of workers, so outputs are byte-identical across executors. Stages stay
unaware of the engine: they hand over a module-level function and picklable items.

- ``serial``: in this process (``workers=1`` of ``local`` is the same).
- ``local``: a ``ProcessPoolExecutor`` with ``workers`` processes (``spawn`` context: no inherited state).
- ``ray``: Ray tasks (``pip install .[ray]``), at most ``workers`` in flight, connecting to ``address`` or
  ``RAY_ADDRESS`` when set, else starting a local Ray instance; a failed task is retried ``retries`` times
  by Ray, then reported with its item (``stages.common.runner.executor_ray``).

On every backend a :class:`~schemas.errors.MiracleError` (a user-facing, deterministic error) is raised at
once without retry; any other exception is retried, then reported as a :class:`TaskError` naming the item.
"""

from __future__ import annotations

import multiprocessing
from collections import deque
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, replace
from typing import Generic, TypeVar

from schemas.errors import ConfigError, MiracleError

T = TypeVar("T")
R = TypeVar("R")

EXECUTORS = ("serial", "local", "ray")

__all__ = ["EXECUTORS", "ExecutorSpec", "TaskError", "map_ordered"]


class TaskError(MiracleError):
    """A work item failed on every try."""


@dataclass(frozen=True)
class ExecutorSpec:
    """Which engine runs the work, and how wide."""

    kind: str = "local"
    workers: int = 2
    retries: int = 2
    address: str | None = None  # Ray cluster address; default: RAY_ADDRESS, else a local instance
    #: ``local`` only: this process takes items too, beside ``workers - 1`` processes (see _map_shared)
    parent_works: bool = False

    def __post_init__(self) -> None:
        if self.kind not in EXECUTORS:
            msg = f"executor {self.kind!r} is not one of {', '.join(EXECUTORS)}"
            raise ConfigError(msg)
        if self.workers < 1:
            msg = f"workers must be at least 1, got {self.workers}"
            raise ConfigError(msg)
        if self.retries < 0:
            msg = f"retries must be at least 0, got {self.retries}"
            raise ConfigError(msg)


def map_ordered(
    fn: Callable[[T], R],
    items: Iterable[T],
    spec: ExecutorSpec,
    *,
    progress: Callable[[int], None] | None = None,
    describe: Callable[[T], str] = lambda item: repr(item)[:80],
) -> list[R]:
    """``[fn(x) for x in items]`` on the chosen engine, in input order; ``progress(1)`` after each item."""
    job = _Job(fn, list(items), spec, progress, describe)
    if not job.work:
        return []
    if spec.kind == "ray":
        return _map_ray(job)
    if spec.kind == "serial" or spec.workers == 1 or len(job.work) == 1:
        return [job.done(job.call(i)) for i in range(len(job.work))]
    if spec.parent_works:
        return _map_shared(job)
    return _map_local(job)


def _failed(item_name: str, tries: int, err: BaseException) -> TaskError:
    msg = f"task {item_name} failed after {tries} tries: {type(err).__name__}: {err}"
    return TaskError(msg)


def _call_with_retries(fn: Callable[[T], R], item: T, retries: int, name: str) -> R:
    last: BaseException | None = None
    for _ in range(retries + 1):
        try:
            return fn(item)
        except MiracleError:
            raise  # a user-facing error is deterministic: retrying cannot help
        except Exception as err:  # retried, then reported with the item
            last = err
    assert last is not None
    raise _failed(name, retries + 1, last) from last


@dataclass(frozen=True)
class _Job(Generic[T, R]):
    """One :func:`map_ordered` call: the function, the items, the engine and whom to tell of progress."""

    fn: Callable[[T], R]
    work: list[T]
    spec: ExecutorSpec
    progress: Callable[[int], None] | None
    describe: Callable[[T], str]

    def call(self, index: int) -> R:
        """Item ``index`` in this process (retried, see :func:`_call_with_retries`)."""
        item = self.work[index]
        return _call_with_retries(self.fn, item, self.spec.retries, self.describe(item))

    def submit(self, pool: ProcessPoolExecutor, index: int) -> Future[R]:
        """Item ``index`` in a pool process (retried there)."""
        item = self.work[index]
        return pool.submit(_call_with_retries, self.fn, item, self.spec.retries, self.describe(item))

    def done(self, result: R) -> R:
        """Tell ``progress`` that one more item is done; return ``result``."""
        if self.progress is not None:
            self.progress(1)
        return result


def _map_local(job: _Job[T, R]) -> list[R]:
    """A process pool; a worker that dies (killed, out of memory) breaks the pool, so the items it left
    unfinished go to a fresh pool, at most ``retries`` times, before the first of them is reported."""
    ctx = multiprocessing.get_context("spawn")
    spec, work = job.spec, job.work
    results: dict[int, R] = {}
    pending = list(range(len(work)))
    for attempt in range(spec.retries + 1):
        broken: BaseException | None = None
        with ProcessPoolExecutor(max_workers=min(spec.workers, len(pending)), mp_context=ctx) as pool:
            futures = {i: job.submit(pool, i) for i in pending}
            for index, future in futures.items():
                try:
                    results[index] = job.done(future.result())
                except BrokenProcessPool as err:
                    broken = err
        pending = [i for i in pending if i not in results]
        if not pending:
            return [results[i] for i in range(len(work))]
        if attempt == spec.retries:
            assert broken is not None
            raise _failed(job.describe(work[pending[0]]), spec.retries + 1, broken) from broken
    raise AssertionError("unreachable")


def _map_shared(job: _Job[T, R]) -> list[R]:
    """``workers - 1`` processes take items from the front while this process takes them from the back, so
    pool processes that are still starting (importing) never make the run slower than one process. A pool
    process is handed one item at a time, so none sits on a backlog while this process runs out of work.
    If a pool process dies, the items left go to :func:`_map_local` (fresh pools, ``retries`` times)."""
    ctx = multiprocessing.get_context("spawn")
    work = job.work
    results: dict[int, R] = {}
    queue = deque(range(len(work)))
    children = min(job.spec.workers, len(work)) - 1
    broken = False
    with ProcessPoolExecutor(max_workers=children, mp_context=ctx) as pool:
        flying: dict[int, Future[R]] = {}
        while (queue or flying) and not broken:
            for index in [i for i, f in flying.items() if f.done()]:
                try:
                    results[index] = job.done(flying.pop(index).result())
                except BrokenProcessPool:
                    broken = True
            while queue and len(flying) < children and not broken:
                index = queue.popleft()
                flying[index] = job.submit(pool, index)
            if queue and not broken:
                index = queue.pop()
                results[index] = job.done(job.call(index))
            elif flying and not broken:
                wait(list(flying.values()), return_when=FIRST_COMPLETED)
    left = [i for i in range(len(work)) if i not in results]
    if left:
        for index, result in zip(left, _map_local(replace(job, work=[work[i] for i in left])), strict=True):
            results[index] = result
    return [results[i] for i in range(len(work))]


def _map_ray(job: _Job[T, R]) -> list[R]:
    from stages.common.runner.executor_ray import map_ray  # noqa: PLC0415 - the optional extra loads on demand

    return map_ray(job.fn, job.work, job.spec, job.progress, job.describe)
