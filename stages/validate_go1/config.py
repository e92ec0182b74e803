"""The Go1 validation stage's configuration."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from stages.common.runner.executor import EXECUTORS
from stages.validate_go1.errors import Go1ConfigError

__all__ = [
    "ABLATIONS",
    "BASELINES",
    "CHANCE",
    "CONTROLLERS",
    "MODEL_CHOICES",
    "SENSORS",
    "Go1Config",
    "ModelChoice",
    "episode_timeout",
]

#: The names the options offer live here, so that the config imports nothing heavy (``miracle validate-go1
#: --help`` loads no MuJoCo); the modules implementing them import them from here.
CONTROLLERS = ("policy", "policy+approach", "chase", "running_mean", "circle_fit", "oracle", "random")
BASELINES = CONTROLLERS[1:]
#: The baselines ``--chance-timeout`` cuts short: they do not find a hidden goal, so they walk to the limit.
CHANCE = ("chase", "random")
#: ``--sensor`` choices: the geometric sensor (a ray to the light in the view) or the rendered camera.
SENSORS = ("geometric", "camera")
#: ``--ablate-reward`` choices (:mod:`~stages.validate_go1.planning`).
ABLATIONS = ("none", "zeros", "random")
ModelChoice = Literal["auto", "menagerie", "builtin"]

MODEL_CHOICES: tuple[ModelChoice, ...] = ("auto", "menagerie", "builtin")


@dataclass(frozen=True)
class Go1Config:
    """What ``miracle validate-go1 POLICY --out REPORT`` does.

    ``scenarios`` is a JSON file (schema ``miracle.scenarios``) replacing the default suite of
    ``suite_size`` static-light and ``hidden_size`` hidden-goal scenarios drawn with ``seed``. ``model``
    picks the Go1: ``auto`` uses Menagerie's when ``menagerie_root`` or the Menagerie cache
    (``menagerie_cache``, else the package default) holds it, else the built-in one. ``baselines`` run
    on the same scenarios after the policy. ``timeout_s`` is the simulated time limit of an episode (a
    scenario's own ``timeout_s`` wins); ``chance_timeout_s`` caps it for ``CHANCE`` (chase and random,
    which walk to the limit where the goal is hidden) outside the human trials. ``resume`` keeps the
    finished scenarios of an earlier run with the same settings. ``humans`` is a dataset whose held-out
    people's test trials become ``human_trials`` more scenarios (group ``human``), with each controller's
    distance to the person's path; only the
    policy and the baselines also in ``human_baselines`` run on them.
    ``ablate_reward`` replaces the learned reward of ``policy`` and ``policy+approach`` (``zeros`` or
    ``random``, :mod:`~stages.validate_go1.planning`): the same suite, as the check that the learned part
    decides. ``sensor`` picks the light sensor (:mod:`~stages.validate_go1.sensing`, or the rendered head
    camera, :mod:`~stages.validate_go1.camera`).
    """

    policy: Path = field(
        metadata={"help": "policy folder written by `miracle export`", "positional": True, "flag": "POLICY"}
    )
    out: Path = field(metadata={"help": "report folder", "metavar": "REPORT"})
    scenarios: Path | None = field(
        default=None,
        metadata={"help": "scenarios JSON (schemas/json/miracle.scenarios.json)", "metavar": "FILE"},
    )
    model: ModelChoice = field(default="auto", metadata={"help": "Go1 model"})
    menagerie_root: Path | None = None
    menagerie_cache: Path | None = None
    seed: int = field(default=0, metadata={"help": "draws the default suite and the sensor noise"})
    suite_size: int = field(default=12, metadata={"help": "static-light scenarios in the default suite"})
    hidden_size: int = field(default=24, metadata={"help": "hidden-goal scenarios in the default suite"})
    timeout_s: float = field(
        default=60.0, metadata={"help": "simulated seconds per episode", "flag": "--timeout"}
    )
    chance_timeout_s: float | None = field(
        default=None,
        metadata={
            "help": "simulated seconds per episode of chase and random (the baselines that walk to the "
            "timeout where the goal is hidden), at most the --timeout or a scenario's own; not on human "
            "trials (their likeness reads the whole path); default: the --timeout",
            "flag": "--chance-timeout",
        },
    )
    humans: Path | None = field(
        default=None,
        metadata={"help": "dataset whose held-out test trials become scenarios too", "metavar": "DATASET"},
    )
    human_trials: int = field(default=30, metadata={"help": "scenarios built from human trials"})
    human_baselines: tuple[str, ...] = field(
        default=BASELINES,
        metadata={
            "help": "comma-separated baselines that run on the human trials too (of --baselines; the policy "
            "always runs)",
            "parse": lambda text: tuple(b.strip() for b in text.split(",") if b.strip()),
        },
    )
    baselines: tuple[str, ...] = field(
        default=BASELINES,
        metadata={
            "help": f"comma-separated baselines ({', '.join(BASELINES)}) or ''",
            "parse": lambda text: tuple(b.strip() for b in text.split(",") if b.strip()),
        },
    )
    ablate_reward: str = field(
        default="none",
        metadata={
            "help": "replace the learned reward (the check that the learned part decides): "
            "zeros = every cell's reward 0, random = drawn per cell per episode; none = the learned one",
            "choices": ABLATIONS,
        },
    )
    sensor: str = field(
        default="geometric",
        metadata={
            "help": "light sensor: geometric = a ray to the light within the view; camera = the head "
            "camera's rendered image (slower; its cost and agreement with the geometric one are reported)",
            "choices": SENSORS,
        },
    )
    bridge: str = field(
        default="none",
        metadata={
            "help": "dds: every controller but the random walk runs as a ROS 2 node in its own process, "
            "over DDS on loopback (docs/DEPLOY.md); none: in-process",
            "choices": ("none", "dds"),
        },
    )
    dds_domain: int = field(default=42, metadata={"help": "DDS domain id of --bridge dds"})
    executor: str = field(default="local", metadata={"help": "where scenarios run", "choices": EXECUTORS})
    workers: int = field(default=2, metadata={"help": "scenarios simulated at once"})
    record: bool = field(default=True, metadata={"help": "do not write the per-episode MCAP files"})
    resume: bool = field(default=True, metadata={"help": "rerun every scenario"})
    progress: bool = field(default=True, metadata={"help": "no progress bar"})

    def __post_init__(self) -> None:
        for name in ("policy", "out", "scenarios", "menagerie_root", "menagerie_cache", "humans"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, Path(value))
        object.__setattr__(self, "baselines", tuple(self.baselines))
        object.__setattr__(self, "human_baselines", tuple(self.human_baselines))
        unknown = sorted((set(self.baselines) | set(self.human_baselines)) - set(BASELINES))
        checks = [
            (self.model in MODEL_CHOICES, f"--model {self.model!r}: use one of {', '.join(MODEL_CHOICES)}"),
            (0 <= self.suite_size <= 1000, f"--suite-size {self.suite_size}: must be 0-1000"),
            (0 <= self.hidden_size <= 1000, f"--hidden-size {self.hidden_size}: must be 0-1000"),
            (0 <= self.human_trials <= 1000, f"--human-trials {self.human_trials}: must be 0-1000"),
            (
                1.0 <= self.timeout_s <= 3600.0,
                f"--timeout {self.timeout_s}: must be 1-3600 simulated seconds",
            ),
            (
                self.chance_timeout_s is None or 1.0 <= self.chance_timeout_s <= 3600.0,
                f"--chance-timeout {self.chance_timeout_s}: must be 1-3600 simulated seconds",
            ),
            (
                not unknown,
                f"--baselines/--human-baselines {unknown}: known baselines are {', '.join(BASELINES)}",
            ),
            (
                self.ablate_reward in ABLATIONS,
                f"--ablate-reward {self.ablate_reward!r}: use one of {', '.join(ABLATIONS)}",
            ),
            (self.sensor in SENSORS, f"--sensor {self.sensor!r}: use one of {', '.join(SENSORS)}"),
            (self.bridge in ("none", "dds"), f"--bridge {self.bridge!r}: use none or dds"),
            (0 <= self.dds_domain <= 232, f"--dds-domain {self.dds_domain}: must be 0-232"),
            (self.executor in EXECUTORS, f"--executor {self.executor!r}: use one of {', '.join(EXECUTORS)}"),
            (1 <= self.workers <= 256, f"--workers {self.workers}: must be 1-256"),
        ]
        for ok, msg in checks:
            if not ok:
                raise Go1ConfigError(msg)

    @property
    def controllers(self) -> tuple[str, ...]:
        """The policy first, then the baselines, in a fixed order."""
        return ("policy", *(c for c in BASELINES if c in self.baselines))

    @property
    def human_controllers(self) -> tuple[str, ...]:
        """The controllers of a scenario built from a human trial: ``controllers`` in ``human_baselines``."""
        return tuple(c for c in self.controllers if c == "policy" or c in self.human_baselines)


def episode_timeout(
    controller: str,
    scenario_timeout: float | None,
    timeout_s: float,
    chance_timeout_s: float | None,
    human: bool,
) -> float:
    """The simulated time limit of ``controller``'s episode: the scenario's own or ``timeout_s``, capped by
    ``chance_timeout_s`` for the ``CHANCE`` baselines outside the human trials."""
    limit = scenario_timeout or timeout_s
    if chance_timeout_s is not None and controller in CHANCE and not human:
        return min(limit, chance_timeout_s)
    return limit
