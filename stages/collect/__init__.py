"""``miracle collect``: DeFINE's task as a browser game, writing exactly what DeFINE writes.

A local aiohttp server serves a three.js page (vendored, nothing from the network) that runs DeFINE's
training and test blocks from DeFINE's own ``StreamingAssets`` settings, checks everything the page posts
against the schemas in ``schemas/`` and the study's rules, and writes each finished trial atomically in
DeFINE's session layout, so ``miracle ingest`` reads it unchanged.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from stages.collect.config import DEFAULT_PORT, DEFAULT_SETTINGS, CollectConfig
from stages.common.lazy import lazy_exports

if TYPE_CHECKING:  # loaded on first use (stages/common/lazy.py): the config imports cheaply
    from stages.collect.run import CollectResult, CollectServer, serve
    from stages.collect.settings import StudySettings, load_settings

__all__ = [
    "DEFAULT_PORT",
    "DEFAULT_SETTINGS",
    "CollectConfig",
    "CollectResult",
    "CollectServer",
    "StudySettings",
    "load_settings",
    "serve",
]
lazy_exports(
    __name__,
    {
        "CollectResult": "stages.collect.run",
        "CollectServer": "stages.collect.run",
        "StudySettings": "stages.collect.settings",
        "load_settings": "stages.collect.settings",
        "serve": "stages.collect.run",
    },
)
