"""Participant splits: the cross-validation folds training uses and the dataset ships (``splits.json``).

Folds are over participants, never episodes, so no person is in both the training and the held-out part.
The participants are sorted (pseudonyms are keyed HMACs, so the sorted order is a random permutation that
differs with every key) and dealt round-robin into ``k`` folds: fold sizes differ by at most one, and every
participant is held out exactly once. Figures computed over all folds therefore hold for any key within
their confidence intervals, while any one fold's figure does not.

The recommended single split takes fold 0 as the test set, fold 1 as the validation set and the rest as
training.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from schemas.errors import ConfigError

__all__ = ["DEFAULT_FOLDS", "Split", "participant_folds", "recommended_split"]

DEFAULT_FOLDS = 5


def participant_folds(participants: Iterable[str], k: int = DEFAULT_FOLDS) -> list[list[str]]:
    """``k`` disjoint, sorted lists of participants whose union is every distinct participant given."""
    people = sorted(set(participants))
    if k < 2:
        raise ConfigError(f"splits: need at least 2 folds, got {k}")
    if len(people) < k:
        msg = f"splits: {len(people)} participants cannot fill {k} folds; use --folds {max(2, len(people))}"
        raise ConfigError(msg)
    return [people[i::k] for i in range(k)]


@dataclass(frozen=True)
class Split:
    """One train / validation / test partition of the participants."""

    train: tuple[str, ...]
    validation: tuple[str, ...]
    test: tuple[str, ...]


def recommended_split(participants: Iterable[str], k: int = DEFAULT_FOLDS) -> Split:
    """Fold 0 is the test set, fold 1 the validation set, the other folds the training set."""
    folds = participant_folds(participants, k)
    return Split(
        train=tuple(sorted(p for fold in folds[2:] for p in fold)),
        validation=tuple(folds[1]),
        test=tuple(folds[0]),
    )
