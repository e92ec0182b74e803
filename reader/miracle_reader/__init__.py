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

from importlib import import_module
from typing import TYPE_CHECKING, Any

from miracle_reader.errors import ReaderError

if TYPE_CHECKING:  # imported on first use at run time, so `miracle_reader.fixity` alone needs no pandas
    from miracle_reader.dataset import (
        FRAME_COLUMNS,
        EpisodeInfo,
        MiracleDataset,
        episode_frame,
        open_dataset,
        read_episode_meta,
    )
    from miracle_reader.episode import CHANNELS, FORMAT_VERSIONS, Episode, decode_episode
    from miracle_reader.steps import ACTION_NAMES, STATE_NAMES, StepDataset, step_features

_LAZY = {
    **dict.fromkeys(
        (
            "FRAME_COLUMNS",
            "EpisodeInfo",
            "MiracleDataset",
            "episode_frame",
            "open_dataset",
            "read_episode_meta",
        ),
        "dataset",
    ),
    **dict.fromkeys(("CHANNELS", "FORMAT_VERSIONS", "Episode", "decode_episode"), "episode"),
    **dict.fromkeys(("ACTION_NAMES", "STATE_NAMES", "StepDataset", "step_features"), "steps"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(import_module(f"miracle_reader.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'miracle_reader' has no attribute {name!r}")


__version__ = "3.0.0"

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
