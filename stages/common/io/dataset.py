"""Read a MIRACLE dataset or handoff bundle from Python: what a receiving lab uses.

Needs only ``mcap``, ``numpy``, ``pandas`` and the schemas (torch only for :class:`StepDataset`)::

    from stages.common.io.dataset import open_dataset

    ds = open_dataset("out/bundle")                    # a dataset folder or a bundle
    ds.check()                                         # [] when every file is intact
    test = ds.episodes(block="test", tier=2)           # filter by tier, participant, block (number or name)
    ep = ds.load(test[0])                              # numpy: ep.t, ep.xy, ep.yaw, ep.stimulus_xy, ep.meta
    df = ds.frame(test[0])                             # pandas: one row per kept frame, df.attrs["episode"]
    steps = ds.torch_steps(tier=1)                     # (state, action) pairs for training

Every episode file is checked against the SHA-256 in ``manifest.json`` before it is read, and read by
:func:`stages.common.io.episode_io.read_episode`, which validates each message against its schema.

State and action features of the training steps: :mod:`stages.common.io.steps`.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from mcap.reader import make_reader

from schemas.errors import ArtifactError
from stages.common.io.bagit import CHECKSUMS, check_checksums
from stages.common.io.episode_contents import decode_episode_metadata
from stages.common.io.episode_io import METADATA_NAME, Episode, read_episode, read_manifest
from stages.common.io.hashing import sha256_file
from stages.common.io.steps import ACTION_NAMES, STATE_NAMES, StepDataset, step_features

__all__ = [
    "ACTION_NAMES",
    "STATE_NAMES",
    "EpisodeInfo",
    "MiracleDataset",
    "StepDataset",
    "open_dataset",
    "read_episode_meta",
    "step_features",
]


@dataclass(frozen=True)
class EpisodeInfo:
    """One ``manifest.json`` entry: where the episode is and what it is (no file is read)."""

    path: str
    sha256: str
    participant: str
    session: int
    trial: int
    block: int | None
    block_name: str
    tier: int | str | None
    rows: int
    duration_s: float

    @property
    def episode_id(self) -> str:
        """The file stem ``<participant>_S<sss>_T<ttt>``."""
        return Path(self.path).stem


def read_episode_meta(path: Path) -> dict[str, Any]:
    """Only the ``episode`` metadata record of an episode file (fast: read from the MCAP summary)."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            records = [r for r in make_reader(handle).iter_metadata() if r.name == METADATA_NAME]
    except FileNotFoundError as err:
        msg = f"{path}: episode file is missing; copy the dataset or bundle again"
        raise ArtifactError(msg) from err
    except Exception as err:  # mcap raises several unrelated types on damaged files
        msg = f"{path}: not a readable MCAP episode ({type(err).__name__}); copy it again"
        raise ArtifactError(msg) from err
    if len(records) != 1:
        msg = f"{path}: expected one metadata record {METADATA_NAME!r}, found {len(records)}"
        raise ArtifactError(msg)
    return decode_episode_metadata(records[0].metadata, path)


def _matches(value: Any, wanted: Any) -> bool:
    if wanted is None:
        return True
    if isinstance(wanted, Collection) and not isinstance(wanted, str):
        return value in wanted
    return bool(value == wanted)


class MiracleDataset:
    """A dataset folder or bundle, opened: ``root``, ``manifest`` (validated), ``is_bundle``."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        self.manifest = read_manifest(self.root)
        self.is_bundle = (self.root / CHECKSUMS).is_file()
        self._infos = [
            EpisodeInfo(**{k: entry[k] for k in EpisodeInfo.__dataclass_fields__})
            for entry in self.manifest["episodes"]
        ]

    def __repr__(self) -> str:
        kind = "bundle" if self.is_bundle else "dataset"
        return f"<MiracleDataset {kind} {self.root}: {len(self._infos)} episodes>"

    def __len__(self) -> int:
        return len(self._infos)

    @property
    def participants(self) -> list[str]:
        """Every pseudonym, sorted."""
        return sorted({i.participant for i in self._infos})

    @property
    def tiers(self) -> list[int | str]:
        """Every assigned tier, sorted (empty until ``miracle tiers`` ran)."""
        return sorted({i.tier for i in self._infos if i.tier is not None}, key=lambda t: (str(type(t)), t))

    def episodes(
        self,
        *,
        tier: Any = None,
        participant: str | Collection[str] | None = None,
        block: int | str | Collection[int | str] | None = None,
        session: int | Collection[int] | None = None,
    ) -> list[EpisodeInfo]:
        """Manifest entries matching every given filter (a value or a collection of values), by path.

        ``block`` matches DeFINE's block number (``1``) or the block name (``"training"``, ``"test"``).
        """
        blocks = [block] if isinstance(block, int | str) else block

        def block_ok(info: EpisodeInfo) -> bool:
            return blocks is None or info.block in blocks or info.block_name in blocks

        return [
            i
            for i in self._infos
            if _matches(i.tier, tier)
            and _matches(i.participant, participant)
            and _matches(i.session, session)
            and block_ok(i)
        ]

    def _info(self, episode: EpisodeInfo | str) -> EpisodeInfo:
        if isinstance(episode, EpisodeInfo):
            return episode
        for info in self._infos:
            if episode in (info.path, info.episode_id):
                return info
        msg = f"{self.root}: no episode {episode!r} in manifest.json; list them with .episodes()"
        raise ArtifactError(msg)

    def load(self, episode: EpisodeInfo | str) -> Episode:
        """The episode as numpy arrays (``t``, ``xy``, ``yaw``, ``stimulus_xy``) with its ``meta``.

        The file's SHA-256 must equal the manifest's; ``meta["tier"]`` is set from the manifest, which is
        authoritative for tiers.
        """
        info = self._info(episode)
        path = self.root / info.path
        digest = sha256_file(path) if path.is_file() else "missing"
        if digest != info.sha256:
            msg = (
                f"{path}: SHA-256 differs from manifest.json ({digest[:12]}); the file changed, copy it again"
            )
            raise ArtifactError(msg)
        ep = read_episode(path)
        return Episode(ep.path, {**ep.meta, "tier": info.tier}, ep.t, ep.xy, ep.yaw, ep.stimulus_xy)

    def check(self) -> list[str]:
        """Fixity findings, one line each (empty: intact): for a bundle every file against
        ``manifest-sha256.txt``, for a dataset every episode against ``manifest.json``. ``miracle verify``
        checks more (schemas of every message, personal data)."""
        if self.is_bundle:
            return check_checksums(self.root)
        findings = []
        for info in self._infos:
            path = self.root / info.path
            if not path.is_file():
                findings.append(f"{path}: listed in manifest.json but missing")
            elif sha256_file(path) != info.sha256:
                findings.append(f"{path}: SHA-256 differs from manifest.json (changed or damaged)")
        return findings

    def meta(self, episode: EpisodeInfo | str) -> dict[str, Any]:
        """Only the episode's metadata (fast; ``tier`` from the manifest), without reading its messages."""
        info = self._info(episode)
        return {**read_episode_meta(self.root / info.path), "tier": info.tier}

    def frame(self, episode: EpisodeInfo | str) -> pd.DataFrame:
        """One row per kept frame: ``t, x, y, yaw, stimulus_x, stimulus_y``; ``attrs["episode"]`` = meta."""
        ep = self.load(episode)
        df = pd.DataFrame(
            {
                "t": ep.t,
                "x": ep.xy[:, 0],
                "y": ep.xy[:, 1],
                "yaw": ep.yaw,
                "stimulus_x": ep.stimulus_xy[:, 0],
                "stimulus_y": ep.stimulus_xy[:, 1],
            }
        )
        df.attrs["episode"] = ep.meta
        return df

    def frames(self, episodes: Sequence[EpisodeInfo] | None = None) -> pd.DataFrame:
        """:meth:`frame` of several episodes (default: all) stacked, keyed by ``episode_id`` and tags."""
        parts = []
        for info in self._infos if episodes is None else episodes:
            df = self.frame(info)
            df.attrs = {}
            parts.append(
                df.assign(
                    episode_id=info.episode_id,
                    participant=info.participant,
                    block=info.block_name,
                    tier=info.tier,
                )
            )
        if not parts:
            return pd.DataFrame(columns=["t", "x", "y", "yaw", "stimulus_x", "stimulus_y", "episode_id"])
        return pd.concat(parts, ignore_index=True)

    def steps(
        self, episodes: Sequence[EpisodeInfo] | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(states, actions, episode_index)`` of :func:`step_features` over ``episodes`` (default: all)."""
        chosen = list(self._infos if episodes is None else episodes)
        states, actions, index = [], [], []
        for k, info in enumerate(chosen):
            s, a = step_features(self.load(info))
            states.append(s)
            actions.append(a)
            index.append(np.full(len(s), k, dtype=np.int64))
        if not chosen:
            return (
                np.zeros((0, len(STATE_NAMES)), np.float32),
                np.zeros((0, 2), np.float32),
                np.zeros(0, np.int64),
            )
        return np.concatenate(states), np.concatenate(actions), np.concatenate(index)

    def torch_steps(self, **filters: Any) -> StepDataset:
        """A :class:`StepDataset` over the episodes that :meth:`episodes` selects with ``filters``."""
        chosen = self.episodes(**filters)
        states, actions, index = self.steps(chosen)
        return StepDataset(states, actions, index, [i.episode_id for i in chosen])


def open_dataset(folder: Path | str) -> MiracleDataset:
    """Open a dataset folder (``miracle ingest``) or a bundle (``miracle handoff``)."""
    return MiracleDataset(Path(folder))
