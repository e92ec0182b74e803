"""A session's trials as DeFINE runs them: blocks, the start of each trial and, in the test block, the goal.

Training block (block 1): every goal is shown and has its fly, the walls stand, the fly circles at
``fly_training_radius``; ``distance`` is to the nearest goal. Test block (block 2, or 1 without a training
block): the walls are removed when ``remove_walls_for_test``, the fly circles at ``fly_test_radius`` and, with
``one_active_goal_in_test``, around one goal drawn at random per trial; that goal is never logged
(``trial_results.distance`` is measured to it). The start of every trial is drawn among ``start_N``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from stages.collect.settings import StudySettings

__all__ = ["TrialSpec", "draw_plan"]


@dataclass(frozen=True)
class TrialSpec:
    """One trial of a session as the server runs it (``active_goal`` None: every goal is active)."""

    trial_num: int
    block_num: int
    trial_in_block: int
    training: bool
    start: tuple[float, float, float]
    active_goal: int | None
    fly_radius: float
    walls: bool

    def for_page(self) -> dict[str, Any]:
        """What the page needs to run the trial (it shows the fly, so it must know where the fly circles)."""
        return {
            "trial_num": self.trial_num,
            "block_num": self.block_num,
            "trial_in_block": self.trial_in_block,
            "training": self.training,
            "start": list(self.start),
            "fly_goals": None if self.active_goal is None else [self.active_goal],
            "fly_radius": self.fly_radius,
            "walls": self.walls,
        }


def draw_plan(settings: StudySettings, rng: np.random.Generator) -> tuple[TrialSpec, ...]:
    """Every trial of one session; deterministic for ``rng``."""
    env = settings.environment
    one_goal = env.get("one_active_goal_in_test") is True
    remove_walls = env.get("remove_walls_for_test") is True
    trials: list[TrialSpec] = []
    n_train = settings.n_training
    for i in range(n_train + settings.n_testing):
        training = i < n_train
        start = settings.starts[int(rng.integers(len(settings.starts)))]
        active = None if training or not one_goal else int(rng.integers(len(settings.goals)))
        trials.append(
            TrialSpec(
                trial_num=i + 1,
                block_num=1 if training or n_train == 0 else 2,
                trial_in_block=i + 1 if training else i + 1 - n_train,
                training=training,
                start=start,
                active_goal=active,
                fly_radius=float(env["fly_training_radius" if training else "fly_test_radius"]),
                walls=training or not remove_walls,
            )
        )
    return tuple(trials)
