"""The one switch on the feature kind: which reward model a kind trains and how its demonstrations are
encoded (``sightings``: :mod:`stages.train.sightmodel` on :mod:`stages.train.sightdata`; the circle kinds
and ``position``: :mod:`stages.train.model` on :mod:`stages.train.data`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from stages.common.nav.mdp import Grid
from stages.common.nav.reward_features import FeatureSpec
from stages.train.data import encode
from stages.train.demos import Demo
from stages.train.model import RewardModel
from stages.train.sightdata import encode_sightings
from stages.train.sightmodel import SightingsReward

__all__ = ["encode_for", "encode_rules", "new_reward"]


def new_reward(spec: FeatureSpec, hidden: tuple[int, ...], seed: int) -> Any:
    """A fresh reward model of ``spec``'s kind (``hidden``: the circle kinds' layers)."""
    if spec.kind == "sightings":
        return SightingsReward(spec.sightings, seed)
    return RewardModel(spec, hidden, seed)


def encode_for(demos: Sequence[Demo], grid: Grid, spec: FeatureSpec, horizon: int) -> Any:
    """``demos`` as the tensors ``spec``'s kind trains on."""
    if spec.kind == "sightings":
        return encode_rules(demos, grid, spec, horizon)
    return encode(demos, grid, spec, horizon)


def encode_rules(demos: Sequence[Demo], grid: Grid, spec: FeatureSpec, horizon: int) -> Any:
    """``demos`` as the sightings tensors (what the fitted rules and the sightings reward read)."""
    return encode_sightings(demos, grid, spec.sightings, spec.seconds_per_step, horizon)
