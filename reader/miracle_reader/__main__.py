"""``python -m miracle_reader verify FOLDER``: check a dataset or bundle with the reader alone.

Prints one line per finding, then a summary; exit 0 when nothing was found, 1 when something was, 2 when
the folder is neither a dataset nor a bundle. A progress bar goes to standard error when it is a terminal.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TextIO

from miracle_reader.errors import ReaderError
from miracle_reader.verify import Progress, no_progress, verify

__all__ = ["main", "text_progress"]

_WIDTH = 30


def text_progress(stream: TextIO) -> Progress:
    """A :class:`~miracle_reader.verify.Progress` drawing ``desc [###   ] done/total unit`` on ``stream``."""

    @contextmanager
    def bar(desc: str, total: int, unit: str) -> Iterator[Callable[[int], None]]:
        done = 0
        shown = -1

        def draw() -> None:
            filled = _WIDTH * done // total if total else _WIDTH
            stream.write(f"\r{desc} [{'#' * filled}{' ' * (_WIDTH - filled)}] {done}/{total} {unit}")
            stream.flush()

        def advance(n: int) -> None:
            nonlocal done, shown
            done += n
            step = _WIDTH * done // total if total else _WIDTH
            if step != shown:
                shown = step
                draw()

        draw()
        try:
            yield advance
        finally:
            stream.write("\r" + " " * (len(desc) + _WIDTH + 40) + "\r")
            stream.flush()

    return bar


def main(argv: list[str] | None = None) -> int:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(prog="python -m miracle_reader", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    check = sub.add_parser(
        "verify",
        help="fixity and MCAP check of a dataset or bundle",
        description="Every file against manifest-sha256.txt (a bundle), every episode against manifest.json "
        "(SHA-256, MCAP records and CRCs, channels, timing, fields, manifest entry), croissant.json.",
    )
    check.add_argument("folder", help="a bundle (miracle handoff) or a dataset folder (miracle ingest)")
    check.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    args = parser.parse_args(argv)
    progress = text_progress(sys.stderr) if args.progress and sys.stderr.isatty() else no_progress
    try:
        result = verify(args.folder, progress=progress)
    except ReaderError as err:
        sys.stderr.write(f"{err}\n")
        return 2
    sys.stdout.writelines(f"{finding}\n" for finding in result.findings)
    status = "ok" if result.ok else f"{len(result.findings)} finding(s)"
    summary = (
        f"verify: {status}: {result.episodes_checked} episodes, {result.frames_checked} frames, "
        f"{result.files_checked} files checked in {result.folder} ({result.kind})\n"
    )
    (sys.stdout if result.ok else sys.stderr).write(summary)
    return 0 if result.ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
