"""The Go1 validation stage's configuration."""

from __future__ import annotations

from dataclasses import dataclass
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

    policy: Path
    out: Path
    scenarios: Path | None = None
    model: ModelChoice = "auto"
    menagerie_root: Path | None = None
    menagerie_cache: Path | None = None
    seed: int = 0
    suite_size: int = 12
    hidden_size: int = 24
    timeout_s: float = 60.0
    humans: Path | None = None
    human_trials: int = 8
    baselines: tuple[str, ...] = BASELINES
    executor: str = "local"
    workers: int = 2
    record: bool = True
    resume: bool = True
    progress: bool = True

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
