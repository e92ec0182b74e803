"""The study design: which participant gets which build, scenario, room, settings, strategy and identity.

``SeedSequence(seed)`` is split once: child 0 draws the study (its own streams for the ids, the operators,
who gets random goals, and the strategies), child ``i + 1`` everything about participant ``i`` (room
first, then layout, details and traits), so with the same share of random-goal sessions a participant's
data do not depend on how many others are simulated after them, and a participant's room, layout and
traits do not depend on ``--strategy``.
"""

from __future__ import annotations

import numpy as np

from stages.simulate.config import SimulateConfig
from stages.simulate.participant import Traits
from stages.simulate.people import draw_operators, participant_details, session_notes, study_ppids
from stages.simulate.session import SessionSpec
from stages.simulate.settings import (
    SCENARIO1_GOALS,
    SCENARIO1_STARTS,
    SCORE_METHODS,
    SessionSettings,
    environment_settings,
    locomotion_settings,
    random_layout,
    room_width,
    scenario_settings,
)
from stages.simulate.strategy import assign_strategies

__all__ = ["design_study"]

_METHOD_WEIGHTS = {"Method 1": 0.25, "Method 2": 0.5, "Method 3": 0.25}


def _build_of(config: SimulateConfig, index: int) -> str:
    if config.build == "mixed":
        return "release" if index % 2 == 0 else "legacy"
    return config.build


def design_study(config: SimulateConfig) -> list[tuple[SessionSpec, Traits, np.random.Generator]]:
    """One (spec, traits, rng) per participant, in participant order."""
    children = np.random.SeedSequence(config.seed).spawn(config.participants + 1)
    ids_rng, operator_rng, share_rng, strategy_rng = (np.random.default_rng(s) for s in children[0].spawn(4))
    ppids = study_ppids(config.participants, ids_rng)
    operators = draw_operators(operator_rng)
    n_random = round(config.random_goal_share * config.participants)
    randomised = set(share_rng.permutation(config.participants)[:n_random].tolist())
    strategies = assign_strategies(config.strategy, config.participants, strategy_rng)
    out = []
    for i, child in enumerate(children[1:]):
        rng = np.random.default_rng(child)
        build = _build_of(config, i)
        if i in randomised:
            room = room_width(rng, config.room_min_m, config.room_max_m)
            starts, goals = random_layout(rng, room / 2.0)
            scenario = config.random_scenario
        else:
            room, starts, goals = 10.0, SCENARIO1_STARTS, SCENARIO1_GOALS  # DeFINE's scenario1 room
            scenario = "scenario1"
        score = None
        if build == "release":
            names = list(_METHOD_WEIGHTS)
            score = dict(SCORE_METHODS[str(rng.choice(names, p=list(_METHOD_WEIGHTS.values())))])
        settings = SessionSettings(
            scenario=scenario_settings(build, config.n_training, config.n_testing, starts, goals),
            environment=environment_settings(
                build, fog_in_test=build == "legacy" and rng.random() < 0.5, room_m=room
            ),
            locomotion=locomotion_settings(),
            score=score,
            starts=starts,
            goals=goals,
        )
        spec = SessionSpec(
            experiment=f"{scenario}_keyboard",
            ppid=ppids[i],
            session_num=1,
            build=build,
            settings=settings,
            details=participant_details(ppids[i], rng),
            notes=session_notes(rng),
            operator=operators[int(rng.integers(len(operators)))],
            n_training=config.n_training,
            n_testing=config.n_testing,
            strategy=strategies[i],
        )
        out.append((spec, Traits.draw(rng), rng))
    return out
