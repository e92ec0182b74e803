"""The training stage's configuration, and the one factory of the settings its parts take."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from stages.common.io.splits import DEFAULT_FOLD_SEED, DEFAULT_FOLDS
from stages.common.nav.mdp import FEATURE_KINDS, canonical_kind
from stages.common.nav.observation import DEFAULT_HALF_ANGLE_DEG, ViewSpec
from stages.common.nav.reward import SightingSpec
from stages.common.nav.reward_features import STIMULUS_MODES, FeatureSpec
from stages.common.runner.executor import EXECUTORS
from stages.train.errors import TrainConfigError

if TYPE_CHECKING:  # torch: loaded when the settings are built, so `miracle train --help` stays light
    from stages.train.evaluate import EvalSettings
    from stages.train.fit import FitSettings

__all__ = ["CURRICULA", "TrainConfig"]

#: ``best-first``: tier 1 (latest trials), then tiers 1-2, 1-3 (the paper's); ``worst-first``: the reverse;
#: ``none``: every tier at once.
CURRICULA = ("best-first", "worst-first", "none")


@dataclass(frozen=True)
class TrainConfig:
    """What ``miracle train DATASET --out RUN`` does.

    Cross-validation over participants in ``folds`` folds (``stages.train.cv``): per fold the main order
    ``curriculum`` trains at most ``epochs`` epochs per stage and keeps each stage's best epoch on the
    fold's validation participants (never the held-out ones); BC likewise within ``bc_epochs``. With
    ``ablation`` every order of :data:`CURRICULA` is trained in every fold from the same initial weights
    (``make evaluate``). ``stimulus``: ``causal`` (the cue as seen at each step) or ``centre`` (the oracle
    reference: the whole track's circle centre, about the goal). ``horizon`` is the fixed planning cap in
    moves; longer demonstrations are left out of training and of the NLL (counted in metrics.json).
    Success: the end point within ``success_radius_m`` of the true goal. Folds run on ``executor``.
    """

    dataset: Path = field(metadata={"help": "dataset folder (ingested and tiered)", "positional": True})
    out: Path = field(metadata={"help": "run folder"})
    curriculum: str = field(
        default="best-first", metadata={"help": "main curriculum order", "choices": CURRICULA}
    )
    features: str = field(
        default="sightings",
        metadata={
            "help": "sightings: the reward reads the in-view sightings (default); circle (relative): the "
            "circle-fit cue + wall (ablation); full: circle + absolute position; position: the paper's",
            "choices": FEATURE_KINDS,
        },
    )
    stimulus: str = field(
        default="causal",
        metadata={
            "help": "causal: the cue as seen up to each step; centre: oracle reference, the whole track's "
            "circle centre (about the goal)",
            "choices": STIMULUS_MODES,
        },
    )
    epochs: int = field(
        default=12, metadata={"help": "most epochs per curriculum stage (the best on validation is kept)"}
    )
    ablation: bool = field(
        default=False, metadata={"help": "also train every other curriculum order in every fold"}
    )
    folds: int = field(default=DEFAULT_FOLDS, metadata={"help": "cross-validation folds over participants"})
    repeats: int = field(
        default=1, metadata={"help": "repeats of the K-fold cross-validation, each with another fold draw"}
    )
    fold_seed: int = field(
        default=DEFAULT_FOLD_SEED,
        metadata={
            "help": "seed of the folds' draw (with the repeat index; independent of the pseudonym key)"
        },
    )
    success_radius_m: float = field(
        default=0.5,
        metadata={
            "help": "success: end point within this many metres of the goal",
            "flag": "--success-radius",
        },
    )
    lr: float = field(
        default=1e-2,
        metadata={"help": "Adam learning rate of the networks (falls to 0 over each stage: cosine)"},
    )
    cost_lr: float = field(default=5e-2, metadata={"help": "learning rate of the move costs"})
    batch_size: int = field(default=8, metadata={"help": "episodes per Adam step"})
    augment: bool = field(
        default=True,
        metadata={
            "help": "train IRL and BC on every room symmetry of each episode (sightings and circle kinds; "
            "stages.train.augment)"
        },
    )
    hidden: tuple[int, ...] = (128, 128)
    grid_cells: int = field(
        default=20, metadata={"help": "grid cells along each room's longer side (cell = room / cells)"}
    )
    fov_deg: float = field(
        default=DEFAULT_HALF_ANGLE_DEG,
        metadata={"help": "field-of-view half angle of the observer (degrees; Unity's default camera)"},
    )
    dt: float = field(default=0.1, metadata={"help": "resampling step in seconds"})
    horizon: int = field(default=48, metadata={"help": "fixed horizon cap in moves"})
    seed: int = field(default=0, metadata={"help": "seed of the weights, batch order and bootstrap"})
    samples_per_episode: int = 4
    bc_epochs: int = field(
        default=100, metadata={"help": "most epochs of behaviour cloning (best on validation kept)"}
    )
    baselines: bool = field(
        default=True,
        metadata={
            "help": "also fit BC and the hand-written rules in every fold (off: IRL, uniform and the humans "
            "only, e.g. for an ablation run whose baselines another run of the same folds holds)"
        },
    )
    executor: str = field(default="local", metadata={"help": "where the folds run", "choices": EXECUTORS})
    workers: int = field(default=2, metadata={"help": "parallel jobs (folds x orders)"})
    progress: bool = field(default=True, metadata={"help": "no progress bars"})
    resume: bool = field(default=True, metadata={"help": "ignore checkpoints of an earlier run"})
    figure_episodes: int = 4

    def feature_spec(self) -> FeatureSpec:
        """The feature spec of the run (its seconds per step are set per job from the stay model)."""
        view = ViewSpec(half_angle_deg=self.fov_deg)
        return FeatureSpec(kind=self.features, stimulus=self.stimulus, sightings=SightingSpec(view=view))

    def fit_settings(self) -> FitSettings:
        """The IRL optimiser settings of every stage (the one place they are built)."""
        from stages.train.fit import FitSettings  # noqa: PLC0415 - torch (see the imports)

        return FitSettings(
            epochs=self.epochs,
            lr=self.lr,
            cost_lr=self.cost_lr,
            batch_size=self.batch_size,
            horizon=self.horizon,
            seed=self.seed,
            augment=self.augments,
            cosine=True,
        )

    @property
    def augments(self) -> bool:
        """Whether training copies episodes by room symmetry (only the kinds without absolute position)."""
        return self.augment and canonical_kind(self.features) in ("sightings", "circle")

    def eval_settings(self) -> EvalSettings:
        """How held-out episodes are scored (the one place they are built)."""
        from stages.train.evaluate import EvalSettings  # noqa: PLC0415 - torch (see the imports)

        return EvalSettings(
            horizon=self.horizon,
            success_radius_m=self.success_radius_m,
            seed=self.seed,
            samples=self.samples_per_episode,
        )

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
            (
                self.stimulus in STIMULUS_MODES,
                f"--stimulus {self.stimulus!r}: use one of {', '.join(STIMULUS_MODES)}",
            ),
            (1 <= self.epochs <= 100_000, f"--epochs {self.epochs}: must be 1-100000"),
            (2 <= self.folds <= 100, f"--folds {self.folds}: must be 2-100"),
            (1 <= self.repeats <= 100, f"--repeats {self.repeats}: must be 1-100"),
            (self.fold_seed >= 0, f"--fold-seed {self.fold_seed}: must be non-negative"),
            (
                0 < self.success_radius_m <= 10,
                f"--success-radius {self.success_radius_m}: must be in (0, 10] m",
            ),
            (self.executor in EXECUTORS, f"--executor {self.executor!r}: use one of {', '.join(EXECUTORS)}"),
            (
                0 < self.lr < 1 and 0 < self.cost_lr < 10,
                f"--lr {self.lr} / --cost-lr {self.cost_lr}: out of range",
            ),
            (1 <= self.batch_size <= 4096, f"--batch-size {self.batch_size}: must be 1-4096"),
            (
                all(1 <= h <= 4096 for h in self.hidden) and self.hidden,
                f"hidden sizes {self.hidden}: 1-4096 each",
            ),
            (4 <= self.grid_cells <= 100, f"--grid-cells {self.grid_cells}: must be 4-100"),
            (0 < self.fov_deg <= 180, f"--fov-deg {self.fov_deg}: must be in (0, 180]"),
            (
                self.stimulus == "causal" or self.features not in ("default", "sightings"),
                "--stimulus centre is the circle cue's oracle row; use it with --features circle",
            ),
            (0.01 <= self.dt <= 5, f"--dt {self.dt}: must be 0.01-5 s"),
            (2 <= self.horizon <= 10_000, f"--horizon {self.horizon}: must be 2-10000 moves"),
            (self.seed >= 0, f"--seed {self.seed}: must be non-negative"),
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
