"""The Ray backend of :func:`stages.common.runner.executor.map_ordered` (``pip install .[ray]``).

Each item is one Ray task (``num_cpus=1``); Ray does the scheduling, the placement on the cluster's nodes
and the retries. Only the width is ours: at most ``spec.workers`` tasks are in flight at once (Ray's
documented pattern for bounding pending tasks, ``ray.wait``), so ``--workers`` means the same on a laptop
and on a cluster. Results are put back in input order, and ``progress(1)`` ticks in input order too.

Retries: an exception in the task (or a dead worker process) is retried by Ray, ``spec.retries`` times
(``max_retries``, ``retry_exceptions=True``). A :class:`~schemas.errors.MiracleError` is deterministic,
so the task hands it back as a value instead of raising it, which Ray does not retry; the driver re-raises
it unchanged. A task that fails on every try is reported as a ``TaskError`` naming its item, after the
tasks already in flight have finished and before any further task is submitted; the lowest failing input
index wins, so the report does not depend on timing. Tasks return their results to the driver (ingest) or
write through ``stages.common.io.atomic`` (a training run), so a failed task never leaves a half-written file.

Connection: ``spec.address``, else ``RAY_ADDRESS``, else a local Ray instance with ``spec.workers`` CPUs.
An instance already initialised in this process (a test session's, a notebook's) is reused as it is.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from schemas.errors import ConfigError, MiracleError
from stages.common.runner.executor import ExecutorSpec, TaskError

__all__ = ["connect", "map_ray"]


@dataclass(frozen=True)
class _Deterministic:
    """A :class:`MiracleError` a task returned instead of raising (so Ray does not retry it)."""

    error: MiracleError


def _run_item(fn: Callable[[Any], Any], item: Any) -> Any:
    """The Ray task: ``fn(item)``; a MiracleError comes back as a value, anything else raises (retried)."""
    try:
        return fn(item)
    except MiracleError as err:
        return _Deterministic(err)


def _import_ray() -> Any:
    try:
        import ray  # noqa: PLC0415 - optional extra
    except ImportError as err:
        msg = "executor 'ray' needs the ray extra: pip install '.[ray]' (or use --executor local)"
        raise ConfigError(msg) from err
    return ray


def connect(spec: ExecutorSpec) -> Any:
    """The ``ray`` module, initialised: reuse this process's instance, else join a cluster or start one."""
    ray = _import_ray()
    if ray.is_initialized():
        return ray
    address = spec.address or os.environ.get("RAY_ADDRESS")
    quiet: dict[str, Any] = {"log_to_driver": False, "logging_level": logging.WARNING}
    try:
        if address:
            ray.init(address=address, **quiet)
        else:
            ray.init(num_cpus=spec.workers, include_dashboard=False, **quiet)
    except ConnectionError as err:
        msg = (
            f"cannot reach the Ray cluster at {address!r} ({err}); start it with `ray start --head` "
            "or unset RAY_ADDRESS to use a local Ray instance"
        )
        raise ConfigError(msg) from err
    return ray


def _failure(ray: Any, err: BaseException, name: str, tries: int) -> MiracleError:
    """The error to raise for a task that failed on every try (the task's own error where Ray kept it)."""
    cause = getattr(err, "cause", None) if isinstance(err, ray.exceptions.RayTaskError) else None
    cause = cause if isinstance(cause, BaseException) else err
    if isinstance(cause, MiracleError):
        return cause
    first = str(cause).strip().splitlines()
    detail = first[-1] if first else ""
    failed = TaskError(f"task {name} failed after {tries} tries: {type(cause).__name__}: {detail[:300]}")
    failed.__cause__ = cause
    return failed


def map_ray(
    fn: Callable[[Any], Any],
    work: list[Any],
    spec: ExecutorSpec,
    progress: Callable[[int], None] | None,
    describe: Callable[[Any], str],
) -> list[Any]:
    """``[fn(x) for x in work]`` as Ray tasks, at most ``spec.workers`` at once, in input order."""
    ray = connect(spec)
    task = ray.remote(num_cpus=1, max_retries=spec.retries, retry_exceptions=True)(_run_item)
    fn_ref = ray.put(fn)
    results: list[Any] = [None] * len(work)
    finished = [False] * len(work)
    failures: dict[int, MiracleError] = {}
    pending: dict[Any, int] = {}
    next_submit = next_tick = 0
    while pending or (next_submit < len(work) and not failures):
        while not failures and next_submit < len(work) and len(pending) < spec.workers:
            pending[task.remote(fn_ref, work[next_submit])] = next_submit
            next_submit += 1
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            index = pending.pop(ref)
            try:
                value = ray.get(ref)
            except ray.exceptions.RayError as err:
                failures[index] = _failure(ray, err, describe(work[index]), spec.retries + 1)
                continue
            if isinstance(value, _Deterministic):
                failures[index] = value.error
                continue
            results[index], finished[index] = value, True
        while next_tick < len(work) and finished[next_tick]:
            next_tick += 1
            if progress is not None:
                progress(1)
    if failures:
        raise failures[min(failures)]
    return results
