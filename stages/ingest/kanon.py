"""Quasi-identifiers (age band, gender, degree) and their k-anonymity across the dataset.

Raw details are mapped to closed vocabularies (free text never passes): age to a band ``lo-hi`` of
``width`` years (``lo = width * floor(age / width)``), gender and degree to fixed words. Then, over the
participants, every combination must be shared by at least ``k`` of them: the band width is doubled
(globally) up to four times the requested width while a smaller group exists; participants still in a
group smaller than ``k`` have all three quasi-identifiers suppressed (null). ``steps`` says what was done.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Any

__all__ = ["Anonymity", "QuasiIdentifiers", "k_anonymise", "normalise_details"]

_GENDER = {"female": "female", "f": "female", "woman": "female", "male": "male", "m": "male", "man": "male"}
_GENDER_DIVERSE = ("diverse", "non-binary", "nonbinary", "other")
_DEGREE = (
    ("doctor", "doctorate"),
    ("phd", "doctorate"),
    ("master", "master"),
    ("msc", "master"),
    ("bachelor", "bachelor"),
    ("bsc", "bachelor"),
    ("school", "school"),
    ("a-level", "school"),
    ("gcse", "school"),
    ("none", "none"),
)


@dataclass(frozen=True)
class QuasiIdentifiers:
    """One participant's raw-but-normalised quasi-identifiers (age as an integer, not yet banded)."""

    age: int | None
    gender: str | None
    degree: str | None


@dataclass(frozen=True)
class Anonymity:
    """The generalised quasi-identifiers per participant and what was done to reach k-anonymity."""

    by_participant: dict[str, dict[str, str | None]]
    width_used: int | None
    suppressed: int
    steps: tuple[str, ...]


def normalise_details(details: dict[str, Any] | None) -> QuasiIdentifiers:
    """Map ``participant_details.json`` to :class:`QuasiIdentifiers` (unknown values become None)."""
    if details is None:
        return QuasiIdentifiers(None, None, None)
    age = details.get("age")
    if isinstance(age, str) and age.strip().isascii() and age.strip().isdigit():
        age = int(age.strip())
    if isinstance(age, float) and age.is_integer():
        age = int(age)
    valid_age = age if isinstance(age, int) and not isinstance(age, bool) and 0 < age < 130 else None
    gender_raw = details.get("gender")
    gender = None
    if isinstance(gender_raw, str) and gender_raw.strip():
        word = gender_raw.strip().lower()
        gender = _GENDER.get(word, "diverse" if word in _GENDER_DIVERSE else "undisclosed")
    degree_raw = details.get("degree")
    degree = None
    if isinstance(degree_raw, str) and degree_raw.strip():
        word = degree_raw.strip().lower()
        degree = next((value for token, value in _DEGREE if token in word), "other")
    return QuasiIdentifiers(valid_age, gender, degree)


def _band(age: int | None, width: int) -> str | None:
    if age is None:
        return None
    low = (age // width) * width
    return f"{low}-{low + width - 1}"


def _small_groups(table: dict[str, tuple[str | None, ...]], k: int) -> set[tuple[str | None, ...]]:
    sizes = Counter(table.values())
    return {combo for combo, n in sizes.items() if n < k}


def k_anonymise(participants: dict[str, QuasiIdentifiers], k: int, width: int) -> Anonymity:
    """Generalise, then suppress, until every quasi-identifier combination has >= ``k`` participants."""
    steps: list[str] = []
    used = width
    table: dict[str, tuple[str | None, ...]] = {}
    for factor in (1, 2, 4):
        used = width * factor
        table = {p: (_band(q.age, used), q.gender, q.degree) for p, q in participants.items()}
        small = _small_groups(table, k)
        if factor > 1:
            steps.append(f"age bands widened to {used} years")
        if not small:
            break
    small = _small_groups(table, k)
    suppressed = sorted(p for p, combo in table.items() if combo in small)
    for p in suppressed:
        table[p] = (None, None, None)
    if suppressed:
        steps.append(
            f"quasi-identifiers suppressed for {len(suppressed)} participant(s) in groups smaller than k={k}"
        )
    if not steps:
        steps.append(f"no generalisation needed: every group has at least k={k} participants")
    all_suppressed = bool(participants) and len(suppressed) == len(participants)
    return Anonymity(
        by_participant={
            p: {"age_band": combo[0], "gender": combo[1], "degree": combo[2]}
            for p, combo in sorted(table.items())
        },
        width_used=None if all_suppressed else used,
        suppressed=len(suppressed),
        steps=tuple(steps),
    )
