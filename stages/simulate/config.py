"""The simulate stage's configuration: how many participants, which DeFINE build, which scenarios."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from stages.simulate.errors import SimulateConfigError
from stages.simulate.strategy import STRATEGY_CHOICES

__all__ = ["BUILDS", "SimulateConfig"]

#: ``legacy``: the sample's older build (4 movement columns, ``n_practice_trials``, no score settings file);
#: ``release``: DeFINE's release build (``Sound On``/``Lights On``, ``scoring_method``, score settings);
#: ``mixed``: a deterministic mix of both, sessions alternating by participant.
BUILDS = ("legacy", "release", "mixed")


@dataclass(frozen=True)
class SimulateConfig:
    """What ``miracle simulate`` writes.

    ``out`` receives ``<scenario>_<locomotion>/<ppid>/S001/`` session folders in DeFINE's format; the true
    goal of every trial, each participant's strategy and the point they meant to end at go to
    ``truth_out`` only. ``random_goal_share`` is the share of participants whose session uses its own
    goals and starts drawn at random inside its own room, ``room_min_m``-``room_max_m`` wide (scenario
    ``random_scenario``), instead of DeFINE's scenario1 with its two fixed goals in a 10 m room.
    ``strategy`` is how the participants read the fly (:mod:`stages.simulate.strategy`). Fields with a
    ``help`` are ``miracle simulate`` options (``pipeline.options``).
    """

    out: Path = field(metadata={"help": "folder for the DeFINE session folders"})
    truth_out: Path = field(metadata={"help": "ground-truth JSON (outside --out)"})
    participants: int = field(default=15, metadata={"help": "participants, one session each"})
    seed: int = field(default=0, metadata={"help": "random seed; same seed, same bytes"})
    build: str = field(default="release", metadata={"help": "DeFINE build to imitate", "choices": BUILDS})
    n_training: int = field(
        default=15, metadata={"help": "trials in the training block", "flag": "--training-trials"}
    )
    n_testing: int = field(default=15, metadata={"help": "trials in the test block", "flag": "--test-trials"})
    random_goal_share: float = field(
        default=1.0,
        metadata={
            "help": "share of sessions with their own random goals, starts and room instead of scenario1's"
        },
    )
    strategy: str = field(
        default="centre",
        metadata={
            "help": "how people read the fly: centre (DeFINE's instruction), near (the near side of its "
            "path), first (anchored on the first sighting), mixed (each person one of them)",
            "choices": STRATEGY_CHOICES,
        },
    )
    room_min_m: float = field(
        default=6.0, metadata={"help": "smallest random room (square, metres)", "flag": "--room-min"}
    )
    room_max_m: float = field(
        default=12.0, metadata={"help": "largest random room (square, metres)", "flag": "--room-max"}
    )
    random_scenario: str = "scenario4"
    force: bool = field(
        default=False, metadata={"help": "write into a non-empty folder that is not a simulation"}
    )
    progress: bool = field(default=True, metadata={"help": "no progress bar"})

    def __post_init__(self) -> None:
        object.__setattr__(self, "out", Path(self.out))
        object.__setattr__(self, "truth_out", Path(self.truth_out))
        if not 1 <= self.participants <= 10_000:
            msg = f"--participants {self.participants}: must be between 1 and 10000"
            raise SimulateConfigError(msg)
        if self.seed < 0:
            msg = f"--seed {self.seed}: must be a non-negative integer"
            raise SimulateConfigError(msg)
        if self.build not in BUILDS:
            msg = f"--build {self.build!r}: unknown DeFINE build; use one of {', '.join(BUILDS)}"
            raise SimulateConfigError(msg)
        if (
            not (0 <= self.n_training <= 200 and 0 <= self.n_testing <= 200)
            or self.n_training + self.n_testing == 0
        ):
            msg = (
                f"trials per block ({self.n_training} training, {self.n_testing} test): each must be 0-200 "
                "and at least one trial in all"
            )
            raise SimulateConfigError(msg)
        if not 0.0 <= self.random_goal_share <= 1.0:
            msg = f"--random-goal-share {self.random_goal_share}: must be between 0 and 1"
            raise SimulateConfigError(msg)
        if self.strategy not in STRATEGY_CHOICES:
            msg = f"--strategy {self.strategy!r}: use one of {', '.join(STRATEGY_CHOICES)}"
            raise SimulateConfigError(msg)
        if not 6.0 <= self.room_min_m <= self.room_max_m <= 40.0:
            msg = (
                f"--room-min {self.room_min_m} / --room-max {self.room_max_m}: need 6 <= min <= max <= 40 m "
                "(a random layout needs 6 m)"
            )
            raise SimulateConfigError(msg)
        if not self.random_scenario.isalnum():
            msg = f"random scenario name {self.random_scenario!r}: use letters and digits only (no '_')"
            raise SimulateConfigError(msg)
        out, truth = self.out.resolve(), self.truth_out.resolve()
        if truth.is_relative_to(out):
            msg = (
                f"--truth-out {self.truth_out} lies inside --out {self.out}; the ground truth must never sit "
                "beside the raw logs: write it elsewhere"
            )
            raise SimulateConfigError(msg)

    @property
    def n_trials(self) -> int:
        """Trials per session (training block first, then the test block)."""
        return self.n_training + self.n_testing
