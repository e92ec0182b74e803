"""The handoff stage's configuration.

``formats`` always holds ``mcap`` (the episodes as ingested, which the loader and ``miracle verify`` read);
``rosbag2`` adds the same episodes as one rosbag2 bag (MCAP storage) per episode. ``licence`` is an SPDX id
from :data:`stages.handoff.licence.LICENCES`: the data licence is the study's choice, CC-BY-4.0 by default.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from stages.handoff.citation import SEMVER
from stages.handoff.errors import HandoffConfigError
from stages.handoff.licence import LICENCES

__all__ = ["FORMATS", "ORIGINS", "HandoffConfig"]

FORMATS = ("mcap", "rosbag2")
ORIGINS = ("auto", "simulated", "recorded")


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

    dataset: Path
    out: Path
    formats: tuple[str, ...] = ("mcap",)
    licence: str = "CC-BY-4.0"
    title: str = "MIRACLE navigation episodes (DeFINE VR)"
    maintainer: str = "the MIRACLE study team"
    contact: str = ""
    origin: str = "auto"
    ethics: str = ""
    funding: str = ""
    workers: int = 1
    dataset_version: str = ""
    simulation: Path | None = None
    progress: bool = field(default=True, compare=False)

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
        dataset, out = self.dataset.resolve(), self.out.resolve()
        if out == dataset or out.is_relative_to(dataset) or dataset.is_relative_to(out):
            msg = (
                f"--out {self.out} overlaps the dataset {self.dataset}; write the bundle to a separate folder"
            )
            raise HandoffConfigError(msg)
        if not 1 <= self.workers <= 256:
            msg = f"--workers {self.workers}: must be between 1 and 256"
            raise HandoffConfigError(msg)
        if self.dataset_version and not SEMVER.match(self.dataset_version):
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
