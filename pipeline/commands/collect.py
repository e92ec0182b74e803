"""``miracle collect --out RAW``: DeFINE's task as a local web game; ``--bots N`` plays it in Chromium."""

from __future__ import annotations

import argparse
import asyncio
import sys

from pipeline.options import add_config_options, build_config
from stages.collect import DEFAULT_PORT, CollectConfig, CollectResult, CollectServer
from stages.simulate.browser_bot import BotConfig, BotResult, play

__all__ = ["register"]

_EPILOG = """\
Sessions are written to RAW/<scenario>_<locomotion>/<ppid>/S<nnn>/ in DeFINE's exact format, one trial at a
time, atomically; `miracle ingest RAW` reads them unchanged. Settings come from DeFINE's StreamingAssets
files (--settings DIR for a lab's own). The server listens on 127.0.0.1 unless --host says otherwise, which
needs --token. Ctrl-C stops it; every finished trial is already on disk.

examples:
  miracle collect --out out/collected                       # open the printed URL in a browser
  miracle collect --out out/collected --bots 2 --trials-per-block 2
  miracle collect --out /data/study --host 0.0.0.0 --token "$(openssl rand -hex 16)" --port 8080
"""


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser(
        "collect",
        help="DeFINE's task as a browser game, writing DeFINE's session format (--bots: simulated players)",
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


async def _main(
    config: CollectConfig, args: argparse.Namespace, done: list[CollectResult]
) -> BotResult | None:
    server = CollectServer(config)
    url = await server.start()
    bots: BotResult | None = None
    try:
        if args.bots > 0:
            print(f"collect: serving {url} to {args.bots} bots", flush=True)
            bot_config = build_config(BotConfig, args, url=server.url, seed=config.seed or 0)
            bots = await play(bot_config)
        else:
            print(f"collect: open {url} in a browser (Ctrl-C stops)", flush=True)
            await asyncio.Event().wait()
    finally:
        done.append(await server.stop())
    return bots


def _run(args: argparse.Namespace) -> int:
    port = args.port if args.port is not None else (0 if args.bots > 0 else DEFAULT_PORT)
    config = build_config(CollectConfig, args, port=port, simulated=args.bots > 0)
    done: list[CollectResult] = []
    try:
        bots = asyncio.run(_main(config, args, done))
    except KeyboardInterrupt:
        bots = None
        print("collect: stopped", file=sys.stderr)
    if done:
        print(done[0].summary())
    if bots is not None:
        print(f"collect: {bots.sessions} bot sessions, {bots.trials} trials in {bots.seconds:.0f} s")
        for shot in bots.screenshots:
            print(f"  screenshot {shot}")
    return 0
