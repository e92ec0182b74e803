"""``splits.json``: the participant folds of :mod:`stages.common.io.splits`, as a file.

``miracle tiers`` writes it beside ``manifest.json`` and lists it in the manifest's ``reports`` (so its
SHA-256 is vouched for, ``miracle verify`` checks it and ``miracle handoff`` copies it into the bundle;
the handoff computes it the same way when the dataset has none).
The folds are repeat 0 of training's cross-validation with the default fold seed (the same function,
:func:`~stages.common.io.splits.layout_folds`, over the same layout groups), so a receiving lab can
reproduce the held-out figures, and the recommended split (fold 0 test, fold 1 validation, the rest
training) gives one fixed partition for everyone else. With layout groups (``grouped_by: "layout"``) no
test person's layout is among the training or validation people, and another pseudonym key gives the same
folds (the people renamed). Format 1 (no ``grouped_by``: the sorted pseudonyms dealt round-robin) is still
read by the reader; the handoff refuses to ship it.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import Any

import schemas
from schemas.errors import ConfigError
from stages.common.io.splits import (
    DEFAULT_FOLD_SEED,
    key_decides,
    layout_folds,
    recommended_split,
)

__all__ = ["BLOCKS_ARE_NOT_SPLITS", "SPLITS_FILE", "SPLITS_FORMAT_VERSION", "splits_record"]

SPLITS_FILE = "splits.json"
#: 2: layout groups drawn with ``fold_seed`` (``grouped_by``); 1: sorted pseudonyms dealt round-robin.
SPLITS_FORMAT_VERSION = 2
BLOCKS_ARE_NOT_SPLITS = (
    "DeFINE's blocks (block_name training / test) are parts of every session: each participant does the "
    "training trials, then the test trials (goals moved, walls possibly removed). They are not a split for "
    "machine learning: the same people are in both. Hold out participants with these folds instead."
)


def splits_record(
    episodes: list[dict[str, Any]],
    folds: int,
    *,
    layouts: Sequence[str | None],
    seed: int = DEFAULT_FOLD_SEED,
) -> dict[str, Any] | None:
    """The ``splits.json`` record of the manifest's ``episodes`` with ``min(folds, participants)`` folds;
    ``layouts``: each episode's layout id (:func:`~stages.common.io.splits.layout_of` of its metadata), in
    the order of ``episodes``. ``None`` with fewer than two participants (nothing can be held out)."""
    if len(layouts) != len(episodes):
        raise ConfigError(f"splits: {len(layouts)} layouts for {len(episodes)} episodes")
    per_person = Counter(e["participant"] for e in episodes)
    if len(per_person) < 2:
        return None
    k = min(folds, len(per_person))
    by_person: dict[str, list[str | None]] = {}
    for e, lay in zip(episodes, layouts, strict=True):
        by_person.setdefault(e["participant"], []).append(lay)
    drawn = layout_folds(per_person, k, layouts=by_person, repeat=0, seed=seed)
    split = recommended_split(drawn.folds)

    def count(people: tuple[str, ...]) -> int:
        return sum(per_person[p] for p in people)

    alone = len(key_decides(per_person, by_person))
    record = {
        "format_version": SPLITS_FORMAT_VERSION,
        "unit": "participant",
        "grouped_by": drawn.grouped_by,
        "fold_seed": seed,
        "layouts": len({x for x in layouts if x is not None}),
        "participants_without_layout": alone,
        "method": _method(drawn.grouped_by, k, seed, alone),
        "k": k,
        "folds": [
            {"fold": i, "participants": list(f), "episodes": count(f)} for i, f in enumerate(drawn.folds)
        ],
        "recommended": {
            "rule": "fold 0 is the test set, fold 1 the validation set, the other folds the training set",
            "train": list(split.train),
            "validation": list(split.validation),
            "test": list(split.test),
            "episodes": {
                "train": count(split.train),
                "validation": count(split.validation),
                "test": count(split.test),
            },
        },
        "blocks": BLOCKS_ARE_NOT_SPLITS,
    }
    schemas.validate("miracle.splits", record, SPLITS_FILE)
    return record


def _method(grouped_by: str, k: int, seed: int, alone: int) -> str:
    draw = f"shuffled with numpy default_rng([{seed}, 0]) and dealt into {k} folds"
    if grouped_by == "participant":
        return (
            f"stages.common.io.splits.layout_folds: fewer than {k} layout groups (or no layouts), so single "
            f"participants in pseudonym order, {draw}: layouts are shared between folds and the pseudonym "
            "key decides who lands where"
        )
    rest = (
        f"; {alone} participants without a layout are groups alone, placed by their pseudonyms"
        if alone
        else ""
    )
    return (
        "stages.common.io.splits.layout_folds: participants who share a layout form one group; the groups, "
        f"named by their layout ids (not the pseudonyms), are {draw}, each to the fold with the fewest "
        "participants: no test person's layout is in another fold, and another pseudonym key gives the "
        f"same folds{rest}. These are repeat 0 of training's cross-validation (stages.train.cv.plan_folds, "
        f"--fold-seed {seed})"
    )
