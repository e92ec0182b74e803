"""Read MIRACLE navigation datasets and bundles into numpy, pandas and PyTorch.

Needs only ``mcap``, ``numpy`` and ``pandas`` (``torch`` for :meth:`MiracleDataset.torch_steps`)::

    from miracle_reader import open_dataset

    ds = open_dataset("BUNDLE")                        # a bundle or a dataset folder
    assert ds.check() == []                            # every file against its checksum
    test = ds.episodes(split="test")                   # or tier=, participant=, block=, session=, split=0
    ep = ds.load(test[0])                              # numpy: ep.t, ep.xy, ep.yaw, ep.stimulus_xy, ep.raw
    df = ds.frame(test[0])                             # pandas: one row per frame, raw columns, flags
    steps = ds.torch_steps(split="train")              # (state, action) pairs for a DataLoader
"""

from miracle_reader.dataset import (
    FRAME_COLUMNS,
    EpisodeInfo,
    MiracleDataset,
    episode_frame,
    open_dataset,
    read_episode_meta,
)
from miracle_reader.episode import CHANNELS, FORMAT_VERSIONS, Episode, decode_episode
from miracle_reader.errors import ReaderError
from miracle_reader.steps import ACTION_NAMES, STATE_NAMES, StepDataset, step_features

__version__ = "2.0.0"

__all__ = [
    "ACTION_NAMES",
    "CHANNELS",
    "FORMAT_VERSIONS",
    "FRAME_COLUMNS",
    "STATE_NAMES",
    "Episode",
    "EpisodeInfo",
    "MiracleDataset",
    "ReaderError",
    "StepDataset",
    "decode_episode",
    "episode_frame",
    "open_dataset",
    "read_episode_meta",
    "step_features",
]
