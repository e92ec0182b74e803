"""The verify stage's progress bars: a :class:`miracle_reader.verify.Progress` drawn with tqdm."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager

from miracle_reader.verify import Progress, no_progress

__all__ = ["bars"]


def bars(enabled: bool) -> Progress:
    """tqdm bars on standard error when ``enabled``, else none."""
    if not enabled:
        return no_progress

    @contextmanager
    def bar(desc: str, total: int, unit: str) -> Iterator[Callable[[int], None]]:
        from tqdm import tqdm  # noqa: PLC0415 (only a verify that shows progress needs it)

        with tqdm(total=total, desc=desc, unit=unit) as shown:
            yield shown.update

    return bar
