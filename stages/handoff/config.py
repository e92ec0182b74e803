"""The handoff stage's configuration.

``formats`` always holds ``mcap`` (the episodes as ingested, which the loader and ``miracle verify`` read);
``rosbag2`` adds the same episodes as one rosbag2 bag (MCAP storage) per episode. ``licence`` is an SPDX id
from :data:`stages.handoff.licence.LICENCES`: the data licence is the study's choice, CC-BY-4.0 by default.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from stages.common.io.folders import require_apart
from stages.handoff.citation import SEMVER
from stages.handoff.errors import HandoffConfigError
from stages.handoff.licence import LICENCES

__all__ = ["FORMATS", "ORIGINS", "HandoffConfig"]

FORMATS = ("mcap", "rosbag2")
ORIGINS = ("auto", "simulated", "recorded")


def _one_format(text: str) -> tuple[str, ...]:
    """``--format NAME`` (``mcap`` is always written)."""
    if text not in FORMATS:
        raise ValueError(f"{text!r}: choose from {', '.join(FORMATS)}")
    return (text,)


@dataclass(frozen=True)
class HandoffConfig:
    """Bundle ``dataset`` into ``out`` for another lab.

    ``title``, ``maintainer``, ``contact``, ``ethics`` (the study's ethical review) and ``funding`` go into
    the dataset card; leave ``contact`` empty rather than naming a person who did not agree to it. ``origin``
    is ``simulated``, ``recorded`` or ``auto`` (simulated when the manifest carries simulator ground truth).
    ``workers`` processes write the rosbag2 bags (the output does not depend on it). ``dataset_version``
    (semver) overrides the derived version (:mod:`stages.handoff.citation`); ``simulation`` is the marker
    ``miracle simulate`` writes into its output (``RAW/.miracle-simulate.json``), whose seed and settings
    the card of simulated data states.
    """

    dataset: Path = field(
        metadata={"help": "dataset folder written by `miracle ingest`", "positional": True, "flag": "DATASET"}
    )
    out: Path = field(metadata={"help": "bundle folder (replaced if it is a bundle)", "metavar": "BUNDLE"})
    formats: tuple[str, ...] = field(
        default=("mcap",),
        metadata={
            "help": "mcap: the episodes as ingested; rosbag2: also a rosbag2 bag (MCAP storage) per episode",
            "flag": "--format",
            "parse": _one_format,
            "metavar": "{" + ",".join(FORMATS) + "}",
        },
    )
    licence: str = field(
        default="CC-BY-4.0",
        metadata={"help": "the data licence, the study's choice", "choices": tuple(sorted(LICENCES))},
    )
    title: str = field(
        default="MIRACLE navigation episodes (DeFINE VR)", metadata={"help": "dataset title for the card"}
    )
    maintainer: str = field(default="the MIRACLE study team", metadata={"help": "who maintains the data"})
    contact: str = field(default="", metadata={"help": "how to reach the maintainer (e-mail or web page)"})
    origin: str = field(
        default="auto",
        metadata={
            "help": "simulated or recorded data (auto: simulated when the manifest carries ground truth)",
            "choices": ORIGINS,
        },
    )
    ethics: str = field(default="", metadata={"help": "the study's ethical review, one line, for the card"})
    funding: str = field(default="", metadata={"help": "who funded the study, one line, for the card"})
    workers: int = field(default=1, metadata={"help": "processes writing rosbag2 bags", "metavar": "N"})
    dataset_version: str = field(
        default="",
        metadata={
            "help": "the dataset's semantic version (empty: <format version>.<ingest batches - 1>.0)",
            "metavar": "X.Y.Z",
        },
    )
    simulation: Path | None = field(
        default=None,
        metadata={
            "help": "simulated data: RAW/.miracle-simulate.json, whose seed and settings the card states",
            "metavar": "FILE",
        },
    )
    progress: bool = field(default=True, compare=False, metadata={"help": "no progress bars"})

    def __post_init__(self) -> None:
        object.__setattr__(self, "dataset", Path(self.dataset))
        object.__setattr__(self, "out", Path(self.out))
        formats = tuple(dict.fromkeys(("mcap", *self.formats)))
        unknown = [f for f in formats if f not in FORMATS]
        if unknown:
            msg = f"unknown handoff format {unknown[0]!r}; choose from {', '.join(FORMATS)}"
            raise HandoffConfigError(msg)
        object.__setattr__(self, "formats", formats)
        if self.licence not in LICENCES:
            msg = f"unknown licence {self.licence!r}; choose an SPDX id from {', '.join(sorted(LICENCES))}"
            raise HandoffConfigError(msg)
        require_apart(
            self.out,
            self.dataset,
            what="DATASET",
            advice="write the bundle to a separate folder",
            error=HandoffConfigError,
        )
        if not 1 <= self.workers <= 256:
            msg = f"--workers {self.workers}: must be between 1 and 256"
            raise HandoffConfigError(msg)
        if self.dataset_version and not SEMVER.fullmatch(self.dataset_version):
            msg = f"--dataset-version {self.dataset_version!r}: give MAJOR.MINOR.PATCH, e.g. 2.0.1"
            raise HandoffConfigError(msg)
        if self.simulation is not None:
            object.__setattr__(self, "simulation", Path(self.simulation))
        if self.origin not in ORIGINS:
            msg = f"unknown origin {self.origin!r}; choose from {', '.join(ORIGINS)}"
            raise HandoffConfigError(msg)
        for name in ("title", "maintainer", "contact", "ethics", "funding"):
            if "\n" in getattr(self, name):
                msg = f"{name} {getattr(self, name)!r} spans several lines; give it on one line"
                raise HandoffConfigError(msg)
