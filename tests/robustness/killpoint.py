"""Run the ``miracle`` CLI and SIGKILL it at its N-th file-system event: precise kill points for the tests.

``python -m tests.robustness.killpoint N miracle-args...`` numbers the calls the pipeline makes to
``os.fdopen`` (a new, still empty file), ``os.fsync`` (a written file before it is durable), ``os.replace``
(the rename that publishes a file) and ``os.unlink`` (sweeping stale files), and kills itself with SIGKILL
at event ``N``:

- after ``fdopen``: the file exists and is empty;
- at ``fsync``: the file is first truncated to half its size (a torn write), then the process dies;
- at ``replace`` and ``unlink``: before the call on odd ``N``, right after it on even ``N``.

``N = 0`` kills nothing and prints ``killpoint events=<count>`` to stderr at exit (to choose ``N``);
a negative ``N`` stalls at event ``-N`` instead (prints ``killpoint stalled`` and sleeps a minute, holding
whatever the run holds, e.g. the output lock), then goes on.
Only the ``ingest`` subcommand is registered (``pipeline.commands.ingest``, with ``pipeline.cli``'s error
handling), so a killed run costs half a second of start-up instead of every stage's imports.
"""

from __future__ import annotations

import argparse
import atexit
import os
import signal
import sys
import time
from typing import Any

_COUNT = 0
_KILL_AT = 0


def _die() -> None:
    os.kill(os.getpid(), signal.SIGKILL)


def _event() -> bool:
    """Count an event; True when this is the one to die at (a stall returns False after its sleep)."""
    global _COUNT  # noqa: PLW0603 - a tiny test harness living in its own process
    _COUNT += 1
    if _COUNT == -_KILL_AT:
        print("killpoint stalled", file=sys.stderr, flush=True)
        time.sleep(60)
    return _COUNT == _KILL_AT


def _install() -> None:
    real_fdopen, real_fsync, real_replace, real_unlink = os.fdopen, os.fsync, os.replace, os.unlink

    def fdopen(fd: int, *args: Any, **kwargs: Any) -> Any:
        handle = real_fdopen(fd, *args, **kwargs)
        if _event():
            _die()
        return handle

    def fsync(fd: int) -> None:
        if _event():
            size = os.fstat(fd).st_size
            os.ftruncate(fd, size // 2)
            _die()
        real_fsync(fd)

    def replace(src: Any, dst: Any, **kwargs: Any) -> None:
        hit = _event()
        if hit and _KILL_AT % 2:
            _die()
        real_replace(src, dst, **kwargs)
        if hit:
            _die()

    def unlink(path: Any, **kwargs: Any) -> None:
        hit = _event()
        if hit and _KILL_AT % 2:
            _die()
        real_unlink(path, **kwargs)
        if hit:
            _die()

    os.fdopen, os.fsync, os.replace, os.unlink = fdopen, fsync, replace, unlink


def main(argv: list[str]) -> int:
    global _KILL_AT  # noqa: PLW0603
    _KILL_AT = int(argv[0])
    _install()
    if _KILL_AT == 0:
        atexit.register(lambda: print(f"killpoint events={_COUNT}", file=sys.stderr))
    from pipeline.commands import ingest  # noqa: PLC0415 - imported after the hooks are in place
    from schemas.errors import MiracleError  # noqa: PLC0415

    parser = argparse.ArgumentParser(prog="miracle")
    ingest.register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv[1:])
    try:
        code: int = args.func(args)
    except MiracleError as err:
        print(f"miracle {args.command}: error: {err}", file=sys.stderr)
        return 2
    return code


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
