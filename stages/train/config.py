"""The training stage's configuration."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from stages.common.nav.mdp import FEATURE_KINDS
from stages.train.errors import TrainConfigError

__all__ = ["CURRICULA", "TrainConfig"]

#: ``best-first``: tier 1 (latest trials), then tiers 1-2, 1-3 (the paper's); ``worst-first``: the reverse;
#: ``none``: every tier at once.
CURRICULA = ("best-first", "worst-first", "none")


@dataclass(frozen=True)
class TrainConfig:
    """What ``miracle train DATASET --out RUN`` does.

    ``epochs`` per curriculum stage of the main order ``curriculum`` (30: the paper's 100 lower the held-out
    NLL a little but make the greedy policy stop short, docs/TRAINING.md); the ablation (``ablation``:
    every order in :data:`CURRICULA`, each trained from the same initial weights) uses ``ablation_epochs``
    per stage (when equal to ``epochs`` the main order is its own ablation row). ``heldout_participants``
    are drawn with ``seed`` and never trained on. ``horizon`` is the fixed planning cap in moves;
    demonstrations with more moves are left out of training (counted in metrics.json).
    ``sample_temperatures`` name the sampled rollouts beside the greedy one.
    """

    dataset: Path
    out: Path
    curriculum: str = "best-first"
    features: str = "relative"
    epochs: int = 30
    ablation: bool = True
    ablation_epochs: int = 30
    lr: float = 1e-3
    cost_lr: float = 5e-2
    batch_size: int = 32
    hidden: tuple[int, ...] = (128, 128)
    cell_size_m: float = 0.5
    dt: float = 0.1
    horizon: int = 48
    heldout_participants: int = 3
    seed: int = 0
    sample_temperatures: tuple[float, ...] = (0.25, 1.0)
    samples_per_episode: int = 4
    bc_epochs: int = 100
    workers: int = 2
    progress: bool = True
    resume: bool = True
    figure_episodes: int = 4

    def __post_init__(self) -> None:
        object.__setattr__(self, "dataset", Path(self.dataset))
        object.__setattr__(self, "out", Path(self.out))
        checks = [
            (
                self.curriculum in CURRICULA,
                f"--curriculum {self.curriculum!r}: use one of {', '.join(CURRICULA)}",
            ),
            (
                self.features in FEATURE_KINDS,
                f"--features {self.features!r}: use one of {', '.join(FEATURE_KINDS)}",
            ),
            (1 <= self.epochs <= 100_000, f"--epochs {self.epochs}: must be 1-100000"),
            (
                1 <= self.ablation_epochs <= 100_000,
                f"--ablation-epochs {self.ablation_epochs}: must be 1-100000",
            ),
            (
                0 < self.lr < 1 and 0 < self.cost_lr < 10,
                f"--lr {self.lr} / --cost-lr {self.cost_lr}: out of range",
            ),
            (1 <= self.batch_size <= 4096, f"--batch-size {self.batch_size}: must be 1-4096"),
            (
                all(1 <= h <= 4096 for h in self.hidden) and self.hidden,
                f"hidden sizes {self.hidden}: 1-4096 each",
            ),
            (0.05 <= self.cell_size_m <= 5, f"--cell-size {self.cell_size_m}: must be 0.05-5 m"),
            (0.01 <= self.dt <= 5, f"--dt {self.dt}: must be 0.01-5 s"),
            (2 <= self.horizon <= 10_000, f"--horizon {self.horizon}: must be 2-10000 moves"),
            (self.heldout_participants >= 1, f"--heldout {self.heldout_participants}: hold out at least one"),
            (self.seed >= 0, f"--seed {self.seed}: must be non-negative"),
            (all(t > 0 for t in self.sample_temperatures), "sample temperatures must be positive"),
            (self.samples_per_episode >= 1, "samples per episode must be at least 1"),
            (self.bc_epochs >= 1, f"--bc-epochs {self.bc_epochs}: must be at least 1"),
            (1 <= self.workers <= 64, f"--workers {self.workers}: must be 1-64"),
        ]
        for ok, msg in checks:
            if not ok:
                raise TrainConfigError(msg)
        if (
            self.out.resolve() == self.dataset.resolve()
            or self.dataset.resolve() in self.out.resolve().parents
        ):
            raise TrainConfigError(f"--out {self.out}: must not be inside the dataset {self.dataset}")
