"""``splits.json``: the participant folds of :mod:`stages.common.io.splits`, as a file.

``miracle tiers`` writes it beside ``manifest.json`` and lists it in the manifest's ``reports`` (so its
SHA-256 is vouched for, ``miracle verify`` checks it and ``miracle handoff`` copies it into the bundle;
the handoff computes it the same way when the dataset has none).
The folds are the ones training cross-validates over (the same function, the same sorted pseudonyms), so a
receiving lab can reproduce the held-out figures, and the recommended split (fold 0 test, fold 1
validation, the rest training) gives one fixed partition for everyone else.
"""

from __future__ import annotations

from collections import Counter
from typing import Any

import schemas
from stages.common.io.splits import participant_folds, recommended_split

__all__ = ["BLOCKS_ARE_NOT_SPLITS", "SPLITS_FILE", "splits_record"]

SPLITS_FILE = "splits.json"
BLOCKS_ARE_NOT_SPLITS = (
    "DeFINE's blocks (block_name training / test) are parts of every session: each participant does the "
    "training trials, then the test trials (goals moved, walls possibly removed). They are not a split for "
    "machine learning: the same people are in both. Hold out participants with these folds instead."
)


def splits_record(episodes: list[dict[str, Any]], folds: int) -> dict[str, Any] | None:
    """The ``splits.json`` record of the manifest's ``episodes`` with ``min(folds, participants)`` folds;
    ``None`` with fewer than two participants (nothing can be held out)."""
    per_person = Counter(e["participant"] for e in episodes)
    if len(per_person) < 2:
        return None
    k = min(folds, len(per_person))
    parts = participant_folds(per_person, k)
    split = recommended_split(per_person, k)

    def count(people: tuple[str, ...] | list[str]) -> int:
        return sum(per_person[p] for p in people)

    record = {
        "format_version": 1,
        "unit": "participant",
        "method": (
            f"stages.common.io.splits.participant_folds: the sorted pseudonyms dealt round-robin into {k} "
            "folds (sizes differ by at most one; the keyed pseudonyms make the order a random permutation)"
        ),
        "k": k,
        "folds": [{"fold": i, "participants": f, "episodes": count(f)} for i, f in enumerate(parts)],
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
