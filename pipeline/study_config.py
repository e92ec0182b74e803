"""``miracle study``'s settings (light: the command's ``--help`` imports no stage that loads torch)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from schemas.errors import ConfigError
from stages.common.runner.executor import EXECUTORS

__all__ = ["POPULATIONS", "StudyConfig"]

#: The simulated populations: ``centre`` is DeFINE's instruction (end at the fly circle's centre), the
#: others strategies the circle rule cannot predict, ``mixed`` one of them per person (docs/SIMULATE.md).
POPULATIONS = ("centre", "near", "mixed")


def _populations(text: str) -> tuple[str, ...]:
    names = tuple(x.strip() for x in text.split(",") if x.strip())
    if not names:
        raise ValueError(f"{text!r}: give population names separated by commas, e.g. centre,mixed")
    return names


@dataclass(frozen=True)
class StudyConfig:
    """What ``miracle study`` runs (module doc). Fields with a ``help`` are options."""

    out: Path = field(default=Path("out/study"), metadata={"help": "study folder"})
    populations: tuple[str, ...] = field(
        default=POPULATIONS,
        metadata={"help": "simulated strategies, comma-separated", "parse": _populations},
    )
    participants: int = field(default=10, metadata={"help": "simulated participants per population"})
    trials: int = field(default=6, metadata={"help": "trials per DeFINE block (training and test)"})
    repeats: int = field(default=3, metadata={"help": "repeats of the K-fold cross-validation"})
    folds: int = field(default=5, metadata={"help": "folds over participants (holding layouts out)"})
    seed: int = field(
        default=0, metadata={"help": "simulation and fold seed (the same for every population)"}
    )
    epochs: int = field(default=8, metadata={"help": "most IRL epochs per curriculum stage"})
    bc_epochs: int = field(default=30, metadata={"help": "most epochs of behaviour cloning"})
    real: Path | None = field(
        default=None,
        metadata={
            "help": "a real DeFINE study folder to score with every population's run",
            "metavar": "RAW",
        },
    )
    executor: str = field(default="local", metadata={"help": "where the folds run", "choices": EXECUTORS})
    workers: int = field(default=2, metadata={"help": "parallel jobs"})
    progress: bool = field(default=True, metadata={"help": "no progress bars"})

    def __post_init__(self) -> None:
        object.__setattr__(self, "out", Path(self.out))
        if self.real is not None:
            object.__setattr__(self, "real", Path(self.real))
        checks = [
            (len(set(self.populations)) == len(self.populations), "--populations: a name is repeated"),
            (all(p.isalnum() for p in self.populations), "--populations: use letters and digits only"),
            (2 <= self.participants <= 1000, f"--participants {self.participants}: must be 2-1000"),
            (1 <= self.trials <= 200, f"--trials {self.trials}: must be 1-200"),
            (1 <= self.repeats <= 100, f"--repeats {self.repeats}: must be 1-100"),
            (2 <= self.folds <= self.participants, f"--folds {self.folds}: must be 2 to --participants"),
            (self.seed >= 0, f"--seed {self.seed}: must be non-negative"),
            (self.epochs >= 1 and self.bc_epochs >= 1, "--epochs / --bc-epochs: must be at least 1"),
            (self.executor in EXECUTORS, f"--executor {self.executor!r}: use one of {', '.join(EXECUTORS)}"),
            (1 <= self.workers <= 256, f"--workers {self.workers}: must be 1-256"),
        ]
        for ok, msg in checks:
            if not ok:
                raise ConfigError(msg)
