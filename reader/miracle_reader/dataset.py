"""A MIRACLE dataset folder or bundle, opened: list, filter and load episodes; numpy, pandas, PyTorch.

Every episode file is checked against the SHA-256 in ``manifest.json`` before it is decoded (the bytes are
read once, hashed and decoded). ``manifest.json`` is authoritative for the curriculum tier of an episode:
``meta["tier"]`` comes from it. ``splits.json`` (participant folds and the recommended split) and, in a
bundle, ``info.json`` and ``stats.json`` are read when present.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Collection, Sequence
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from miracle_reader.episode import FORMAT_VERSIONS, METADATA_NAME, Episode, decode_episode, decode_metadata
from miracle_reader.errors import ReaderError
from miracle_reader.fixity import CHECKSUMS, check_checksums, sha256_file
from miracle_reader.steps import STATE_NAMES, StepDataset, step_features

__all__ = [
    "FRAME_COLUMNS",
    "EpisodeInfo",
    "MiracleDataset",
    "episode_frame",
    "open_dataset",
    "read_episode_meta",
]

MANIFEST = "manifest.json"
SPLITS = "splits.json"
SPLIT_NAMES = ("train", "validation", "test")
#: The columns every :meth:`MiracleDataset.frame` has, in order; then ``raw_<column>`` for each source
#: column (the original text) and ``repaired``.
FRAME_COLUMNS = ("t", "x", "y", "yaw", "stimulus_x", "stimulus_y", "stimulus_reconstructed", "row_index")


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
    from mcap.reader import make_reader  # noqa: PLC0415 (only this summary read needs mcap's reader)

    path = Path(path)
    try:
        with path.open("rb") as handle:
            records = [(r.name, dict(r.metadata)) for r in make_reader(handle).iter_metadata()]
    except FileNotFoundError as err:
        raise ReaderError(f"{path}: episode file is missing; copy the dataset or bundle again") from err
    except Exception as err:  # mcap raises several unrelated types on damaged files
        msg = f"{path}: not a readable MCAP episode ({type(err).__name__}); copy it again"
        raise ReaderError(msg) from err
    return decode_metadata([r for r in records if r[0] == METADATA_NAME], path)


def episode_frame(ep: Episode) -> pd.DataFrame:
    """One row per kept frame (:data:`FRAME_COLUMNS`, the raw columns, ``repaired``); ``attrs["episode"]``."""
    columns: dict[str, Any] = {
        "t": ep.t,
        "x": ep.xy[:, 0],
        "y": ep.xy[:, 1],
        "yaw": ep.yaw,
        "stimulus_x": ep.stimulus_xy[:, 0],
        "stimulus_y": ep.stimulus_xy[:, 1],
        "stimulus_reconstructed": ep.stimulus_reconstructed,
        "row_index": ep.row_index,
    }
    columns.update({f"raw_{name}": texts for name, texts in ep.raw.items()})
    columns["repaired"] = ep.repaired
    df = pd.DataFrame(columns, copy=False)
    df.attrs["episode"] = ep.meta
    return df


def _matches(value: Any, wanted: Any) -> bool:
    if wanted is None:
        return True
    if isinstance(wanted, Collection) and not isinstance(wanted, str):
        return value in wanted
    return bool(value == wanted)


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_bytes())
    except FileNotFoundError:
        return None
    except (OSError, ValueError, RecursionError) as err:
        raise ReaderError(f"{path}: unreadable JSON ({err}); copy it again") from err


def _infos(manifest: Any, path: Path) -> list[EpisodeInfo]:
    if not isinstance(manifest, dict) or manifest.get("format_version") not in FORMAT_VERSIONS:
        version = manifest.get("format_version") if isinstance(manifest, dict) else None
        supported = ", ".join(map(str, FORMAT_VERSIONS))
        raise ReaderError(
            f"{path}: dataset format version {version!r}; this miracle_reader reads {supported}"
        )
    names = [f.name for f in fields(EpisodeInfo)]
    try:
        return [EpisodeInfo(**{k: entry[k] for k in names}) for entry in manifest["episodes"]]
    except (KeyError, TypeError) as err:
        raise ReaderError(f"{path}: an episode entry lacks {err}; not a MIRACLE manifest") from err


class MiracleDataset:
    """A dataset folder or bundle, opened: ``root``, ``manifest``, ``is_bundle``, ``splits``, ``info``."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        manifest_path = self.root / MANIFEST
        self.manifest = _read_json(manifest_path)
        if self.manifest is None:
            raise ReaderError(f"{manifest_path}: no manifest; is {self.root} a MIRACLE dataset or bundle?")
        self._infos = _infos(self.manifest, manifest_path)
        self.is_bundle = (self.root / CHECKSUMS).is_file()
        #: ``splits.json`` (participant folds, the recommended split), or None when the folder has none.
        self.splits: dict[str, Any] | None = _read_json(self.root / SPLITS)
        #: ``info.json`` (features, units, counts; bundles), or None.
        self.info: dict[str, Any] | None = _read_json(self.root / "info.json")
        #: ``stats.json`` (per-feature statistics; bundles), or None.
        self.stats: dict[str, Any] | None = _read_json(self.root / "stats.json")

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

    def split_participants(self, split: str | int) -> list[str]:
        """The participants of the recommended split (``"train"``, ``"validation"``, ``"test"``) or of
        cross-validation fold ``split`` (an int), from ``splits.json``."""
        if self.splits is None:
            raise ReaderError(f"{self.root / SPLITS}: no splits.json (run `miracle tiers` on the dataset)")
        try:
            if isinstance(split, int) and not isinstance(split, bool):
                return list(self.splits["folds"][split]["participants"])
            if split in SPLIT_NAMES:
                return list(self.splits["recommended"][split])
        except (KeyError, IndexError, TypeError) as err:
            raise ReaderError(f"{self.root / SPLITS}: no split {split!r} ({err!r})") from err
        raise ReaderError(f"split {split!r}: choose one of {', '.join(SPLIT_NAMES)} or a fold number")

    def episodes(
        self,
        *,
        tier: Any = None,
        participant: str | Collection[str] | None = None,
        block: int | str | Collection[int | str] | None = None,
        session: int | Collection[int] | None = None,
        split: str | int | None = None,
    ) -> list[EpisodeInfo]:
        """Manifest entries matching every given filter (a value or a collection of values), by path.

        ``block`` matches DeFINE's block number (``1``) or the block name (``"training"``, ``"test"``);
        ``split`` the participants of a split of ``splits.json`` (:meth:`split_participants`).
        """
        blocks = [block] if isinstance(block, int | str) else block
        people = None if split is None else set(self.split_participants(split))

        def block_ok(info: EpisodeInfo) -> bool:
            return blocks is None or info.block in blocks or info.block_name in blocks

        return [
            i
            for i in self._infos
            if _matches(i.tier, tier)
            and _matches(i.participant, participant)
            and _matches(i.session, session)
            and (people is None or i.participant in people)
            and block_ok(i)
        ]

    def _info(self, episode: EpisodeInfo | str) -> EpisodeInfo:
        if isinstance(episode, EpisodeInfo):
            return episode
        for info in self._infos:
            if episode in (info.path, info.episode_id):
                return info
        msg = f"{self.root}: no episode {episode!r} in manifest.json; list them with .episodes()"
        raise ReaderError(msg)

    def load(self, episode: EpisodeInfo | str) -> Episode:
        """The episode as numpy arrays with its ``meta`` (``meta["tier"]`` from the manifest).

        The file's SHA-256 must equal the manifest's (the bytes are hashed once and then decoded).
        """
        info = self._info(episode)
        path = self.root / info.path
        try:
            data = path.read_bytes()
        except FileNotFoundError as err:
            raise ReaderError(f"{path}: listed in manifest.json but missing; copy it again") from err
        digest = hashlib.sha256(data).hexdigest()
        if digest != info.sha256:
            msg = (
                f"{path}: SHA-256 differs from manifest.json ({digest[:12]}); the file changed, copy it again"
            )
            raise ReaderError(msg)
        ep = decode_episode(data, path)
        if ep.meta.get("episode_id") != info.episode_id:
            raise ReaderError(f"{path}: holds episode {ep.meta.get('episode_id')!r}, not {info.episode_id!r}")
        return replace(ep, meta={**ep.meta, "tier": info.tier})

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
        """One row per kept frame: :data:`FRAME_COLUMNS`, ``raw_<column>`` (the original text of every
        source column) and ``repaired``; ``attrs["episode"]`` = the metadata."""
        return episode_frame(self.load(episode))

    def frames(self, episodes: Sequence[EpisodeInfo] | None = None) -> pd.DataFrame:
        """:meth:`frame` of several episodes (default: all) stacked, with ``episode_id``, ``participant``,
        ``block`` and ``tier`` columns (raw columns a source lacks are empty there)."""
        parts = []
        for info in self._infos if episodes is None else episodes:
            df = self.frame(info)
            df.attrs = {}
            n = len(df)
            df["episode_id"] = [info.episode_id] * n
            df["participant"] = [info.participant] * n
            df["block"] = [info.block_name] * n
            df["tier"] = [info.tier] * n
            parts.append(df)
        if not parts:
            return pd.DataFrame(
                columns=[*FRAME_COLUMNS, "repaired", "episode_id", "participant", "block", "tier"]
            )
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
