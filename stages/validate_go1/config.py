"""The Go1 validation stage's configuration."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from stages.common.runner.executor import EXECUTORS
from stages.validate_go1.baselines import BASELINES
from stages.validate_go1.errors import Go1ConfigError
from stages.validate_go1.model import ModelChoice

__all__ = ["MODEL_CHOICES", "Go1Config"]

MODEL_CHOICES: tuple[ModelChoice, ...] = ("auto", "menagerie", "builtin")


@dataclass(frozen=True)
class Go1Config:
    """What ``miracle validate-go1 POLICY --out REPORT`` does.

    ``scenarios`` is a JSON file (schema ``miracle.scenarios``) replacing the default suite of
    ``suite_size`` static-light and ``hidden_size`` hidden-goal scenarios drawn with ``seed``. ``model``
    picks the Go1: ``auto`` uses Menagerie's when ``menagerie_root`` or the Menagerie cache
    (``menagerie_cache``, else the package default) holds it, else the built-in one. ``baselines`` run
    on the same scenarios after the policy. ``timeout_s`` is the simulated time limit of an episode (a
    scenario's own ``timeout_s`` wins). ``resume`` keeps the finished scenarios of an earlier run with
    the same settings. ``humans`` is a dataset whose held-out people's test trials become ``human_trials``
    more scenarios (group ``human``), with each controller's distance to the person's path.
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
    humans: Path | None = field(
        default=None,
        metadata={"help": "dataset whose held-out test trials become scenarios too", "metavar": "DATASET"},
    )
    human_trials: int = field(default=8, metadata={"help": "scenarios built from human trials"})
    baselines: tuple[str, ...] = field(
        default=BASELINES,
        metadata={
            "help": f"comma-separated baselines ({', '.join(BASELINES)}) or ''",
            "parse": lambda text: tuple(b.strip() for b in text.split(",") if b.strip()),
        },
    )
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
        unknown = sorted(set(self.baselines) - set(BASELINES))
        checks = [
            (self.model in MODEL_CHOICES, f"--model {self.model!r}: use one of {', '.join(MODEL_CHOICES)}"),
            (0 <= self.suite_size <= 1000, f"--suite-size {self.suite_size}: must be 0-1000"),
            (0 <= self.hidden_size <= 1000, f"--hidden-size {self.hidden_size}: must be 0-1000"),
            (0 <= self.human_trials <= 1000, f"--human-trials {self.human_trials}: must be 0-1000"),
            (
                1.0 <= self.timeout_s <= 3600.0,
                f"--timeout {self.timeout_s}: must be 1-3600 simulated seconds",
            ),
            (not unknown, f"--baselines {unknown}: known baselines are {', '.join(BASELINES)}"),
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
