"""Participant splits: the cross-validation folds training uses and the dataset ships (``splits.json``).

Folds are over participants, never episodes, so no person is in both the training and the held-out part.
**Layout groups** (:func:`layout_folds`): participants who share a layout (:func:`layout_of`: the goals
and starts shown) form one group, so no test person's layout is ever among the other folds' people (the
model memorises layouts: issue 17). Groups are named by their sorted layout ids (a function of the goals,
never of the pseudonym key), ordered by that name, shuffled with ``default_rng([fold_seed, repeat])`` and
dealt one by one into the fold with the fewest participants so far: a new key gives the same folds (the
people renamed). A participant without any layout is a group alone, named by the pseudonym (the key then
decides their fold: :func:`key_decides`); with fewer groups than folds (everyone in one fixed layout) the
folds cannot hold layouts out and fall back to single participants (``grouped_by == "participant"``).

``stages.train.cv.plan_folds`` cross-validates over these folds; ``splits.json`` ships repeat 0 of the
default :data:`DEFAULT_FOLD_SEED` and the recommended single split (:func:`recommended_split`): fold 0 the
test set, fold 1 the validation set, the rest training, so with layout groups it holds layouts out too.

:func:`participant_folds` (sorted pseudonyms dealt round-robin: format 1 of ``splits.json``, which shares
layouts between the parts and changes with the key) is kept for artifacts made before.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from schemas.errors import ConfigError

__all__ = [
    "DEFAULT_FOLDS",
    "DEFAULT_FOLD_SEED",
    "LayoutFolds",
    "Layouts",
    "Split",
    "key_decides",
    "layout_folds",
    "layout_groups",
    "layout_of",
    "layouts_held_out",
    "participant_folds",
    "recommended_split",
]

DEFAULT_FOLDS = 5
#: The seed of the folds' draw training uses by default (``miracle train --fold-seed``) and splits.json.
DEFAULT_FOLD_SEED = 0

#: Each participant's layout ids (one per episode; ``None`` for an episode without any layout).
Layouts = Mapping[str, Iterable[str | None]]


def layout_of(info: Mapping[str, Any]) -> str | None:
    """An episode's layout id: ``meta["layout"]`` where ingest wrote one, else a hash of its room and goals
    (the same goals in the same room are the same layout), else ``None``."""
    layout = info.get("layout")
    if layout:
        return str(layout)
    goals = info.get("goals")
    if not goals:
        return None
    text = json.dumps({"room": info.get("room_size"), "goals": np.round(goals, 2).tolist()})
    return "goals-" + hashlib.sha256(text.encode()).hexdigest()[:12]


def layout_groups(participants: Iterable[str], layouts: Layouts) -> list[list[str]]:
    """Participants linked by a shared layout (union-find), each group sorted, the groups ordered by their
    sorted layout ids (or, without any, the person)."""
    people = sorted(set(participants))
    parent = {p: p for p in people}

    def root(p: str) -> str:
        while parent[p] != p:
            parent[p] = parent[parent[p]]
            p = parent[p]
        return p

    owner: dict[str, str] = {}
    for p in people:
        for lay in layouts.get(p, ()):
            if lay is not None:
                parent[root(p)] = root(owner.setdefault(lay, p))
    members: dict[str, list[str]] = {}
    for p in people:
        members.setdefault(root(p), []).append(p)

    def name(group: list[str]) -> str:
        own = sorted({lay for p in group for lay in layouts.get(p, ()) if lay is not None})
        return "|".join(own) if own else "participant:" + group[0]

    return sorted(members.values(), key=name)


def layouts_held_out(participants: Iterable[str], layouts: Layouts, k: int) -> bool:
    """Whether ``k`` folds can hold layouts out: at least ``k`` groups of participants sharing layouts."""
    return len(layout_groups(participants, layouts)) >= k


def key_decides(participants: Iterable[str], layouts: Layouts) -> list[str]:
    """Participants without any layout id: the pseudonym key decides their fold (module doc)."""
    return sorted(p for p in set(participants) if not any(x is not None for x in layouts.get(p, ())))


@dataclass(frozen=True)
class LayoutFolds:
    """``k`` disjoint sorted folds of participants, and how they were made: ``"layout"`` (layout groups
    dealt) or ``"participant"`` (single participants: fewer layout groups than folds, or no layouts)."""

    folds: tuple[tuple[str, ...], ...]
    grouped_by: Literal["layout", "participant"]


def layout_folds(
    participants: Iterable[str],
    k: int,
    *,
    layouts: Layouts,
    repeat: int = 0,
    seed: int = DEFAULT_FOLD_SEED,
) -> LayoutFolds:
    """The ``k`` folds of repeat ``repeat`` drawn with ``seed`` (module doc); ``layouts``: each
    participant's layout ids."""
    people = _checked(participants, k)
    held_out = layouts_held_out(people, layouts, k)
    groups = layout_groups(people, layouts) if held_out else [[p] for p in people]
    order = np.random.default_rng([seed, repeat]).permutation(len(groups))
    parts: list[list[str]] = [[] for _ in range(k)]
    for g in order:
        smallest = min(range(k), key=lambda i: (len(parts[i]), i))
        parts[smallest] += groups[g]
    grouped = held_out and len(key_decides(people, layouts)) < len(people)
    return LayoutFolds(tuple(tuple(sorted(f)) for f in parts), "layout" if grouped else "participant")


def participant_folds(participants: Iterable[str], k: int = DEFAULT_FOLDS) -> list[list[str]]:
    """Format 1 of ``splits.json`` (module doc): the sorted pseudonyms dealt round-robin into ``k`` folds."""
    people = _checked(participants, k)
    return [people[i::k] for i in range(k)]


def _checked(participants: Iterable[str], k: int) -> list[str]:
    people = sorted(set(participants))
    if k < 2:
        raise ConfigError(f"splits: need at least 2 folds, got {k}")
    if len(people) < k:
        msg = f"splits: {len(people)} participants cannot fill {k} folds; use --folds {max(2, len(people))}"
        raise ConfigError(msg)
    return people


@dataclass(frozen=True)
class Split:
    """One train / validation / test partition of the participants."""

    train: tuple[str, ...]
    validation: tuple[str, ...]
    test: tuple[str, ...]


def recommended_split(folds: Sequence[Sequence[str]]) -> Split:
    """Fold 0 is the test set, fold 1 the validation set, the other folds the training set."""
    if len(folds) < 2:
        raise ConfigError(f"splits: need at least 2 folds, got {len(folds)}")
    return Split(
        train=tuple(sorted(p for fold in folds[2:] for p in fold)),
        validation=tuple(sorted(folds[1])),
        test=tuple(sorted(folds[0])),
    )
