"""``miracle collect --out RAW``: DeFINE's task as a local web game; ``--bots N`` plays it in Chromium."""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
from typing import TYPE_CHECKING

from pipeline.options import add_config_options, build_config

if TYPE_CHECKING:
    from stages.collect.config import CollectConfig
    from stages.collect.run import CollectResult, CollectServer
    from stages.simulate.browser_bot import BotResult

__all__ = ["HELP", "register"]

HELP = "DeFINE's task as a browser game, writing DeFINE's session format (--bots: simulated players)"

_EPILOG = """\
Sessions are written to RAW/<scenario>_<locomotion>/<ppid>/S<nnn>/ in DeFINE's exact format, one trial at a
time, atomically; `miracle ingest RAW` reads them unchanged. Settings come from DeFINE's StreamingAssets
files (--settings DIR for a lab's own). The server listens on 127.0.0.1 unless --host says otherwise, which
needs --token. Ctrl-C or SIGTERM stops it; every finished trial is already on disk.

examples:
  miracle collect --out out/collected                       # open the printed URL in a browser
  miracle collect --out out/collected --bots 2 --trials-per-block 2
  miracle collect --out /data/study --host 0.0.0.0 --token "$(openssl rand -hex 16)" --port 8080
"""


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from stages.collect.config import CollectConfig  # noqa: PLC0415 - built only when chosen
    from stages.simulate.browser_bot import BotConfig  # noqa: PLC0415 - built only when chosen

    parser = sub.add_parser(
        "collect",
        help=HELP,
        description=(
            "Serve DeFINE's training and test blocks as a three.js page: consent and participant details, "
            "the room, the fly circling the hidden goal, keyboard locomotion at DeFINE's speeds, scores "
            "after each block and a leaderboard of nicknames. Everything the page posts is checked before it "
            "is written."
        ),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_config_options(parser, CollectConfig)
    add_config_options(parser, BotConfig)
    parser.set_defaults(func=_run)


async def _until_stopped(server: CollectServer, args: argparse.Namespace, seed: int) -> BotResult | None:
    """Serve people until stopped, or ``--bots`` until they finish."""
    import asyncio  # noqa: PLC0415 - loaded to run (pipeline/commands/__init__.py)

    from stages.simulate.browser_bot import BotConfig, play  # noqa: PLC0415 - loaded to run

    if args.bots > 0:
        print(f"collect: serving {server.url} to {args.bots} bots", flush=True)
        return await play(build_config(BotConfig, args, url=server.url, seed=seed))
    print(f"collect: open {server.url} in a browser (Ctrl-C stops)", flush=True)
    await asyncio.Event().wait()
    return None


async def _main(
    config: CollectConfig, args: argparse.Namespace, done: list[CollectResult]
) -> BotResult | None:
    """Run the server; SIGTERM (a service manager, ``kill``) and SIGINT (Ctrl-C) cancel the serving task,
    so both end with the same closing lines."""
    import asyncio  # noqa: PLC0415 - loaded to run

    from stages.collect.run import CollectServer  # noqa: PLC0415 - aiohttp loads only to serve

    server = CollectServer(config)
    await server.start()
    work = asyncio.ensure_future(_until_stopped(server, args, config.seed or 0))
    with contextlib.suppress(NotImplementedError):  # no loop signal handlers on Windows: Ctrl-C only
        loop = asyncio.get_running_loop()
        # SIGINT too: a process started with SIGINT ignored (a background job, a test runner's worker)
        # inherits that, and Python then installs no KeyboardInterrupt: Ctrl-C would never stop the server
        for sig in (signal.SIGTERM, signal.SIGINT):
            loop.add_signal_handler(sig, work.cancel)
    try:
        return await work
    finally:
        done.append(await server.stop())


def _run(args: argparse.Namespace) -> int:
    import asyncio  # noqa: PLC0415 - loaded to run

    from stages.collect.config import DEFAULT_PORT, CollectConfig  # noqa: PLC0415 - loaded to run

    port = args.port if args.port is not None else (0 if args.bots > 0 else DEFAULT_PORT)
    config = build_config(CollectConfig, args, port=port, simulated=args.bots > 0)
    done: list[CollectResult] = []
    try:
        bots = asyncio.run(_main(config, args, done))
    except (KeyboardInterrupt, asyncio.CancelledError):  # Ctrl-C, or SIGTERM cancelling the serving task
        bots = None
        print("collect: stopped", file=sys.stderr)
    if done:
        print(done[0].summary())
    if bots is not None:
        print(f"collect: {bots.sessions} bot sessions, {bots.trials} trials in {bots.seconds:.0f} s")
        for shot in bots.screenshots:
            print(f"  screenshot {shot}")
    return 0
