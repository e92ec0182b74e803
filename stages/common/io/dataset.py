"""The project's loader is the standalone reader :mod:`miracle_reader` (``reader/``), re-exported here.

One source: ``reader/miracle_reader`` is installed with the project (``pyproject.toml``) and copied into
every bundle as ``BUNDLE/reader/`` (``pip install BUNDLE/reader``). It needs only ``mcap``, ``numpy`` and
``pandas`` (``torch`` for :meth:`~miracle_reader.MiracleDataset.torch_steps`); see ``reader/README.md``.
"""

from __future__ import annotations

from miracle_reader import (
    ACTION_NAMES,
    FRAME_COLUMNS,
    STATE_NAMES,
    Episode,
    EpisodeInfo,
    MiracleDataset,
    ReaderError,
    StepDataset,
    open_dataset,
    read_episode_meta,
    step_features,
)

__all__ = [
    "ACTION_NAMES",
    "FRAME_COLUMNS",
    "STATE_NAMES",
    "Episode",
    "EpisodeInfo",
    "MiracleDataset",
    "ReaderError",
    "StepDataset",
    "open_dataset",
    "read_episode_meta",
    "step_features",
]
