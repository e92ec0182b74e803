"""The YAML front matter of the bundle's ``README.md``: the dataset card metadata that hubs read (the
Hugging Face Hub's dataset card keys: licence, task categories, size category, tags, pretty name).

Written with the standard library: every value is a JSON string or number, which YAML reads as the same
scalar, so no YAML library is needed and the text is the same bytes for the same inputs.
"""

from __future__ import annotations

import json

__all__ = ["HUB_LICENCES", "TAGS", "TASK_CATEGORIES", "front_matter", "size_category"]

#: SPDX id (``--licence``) -> the Hub's licence id
HUB_LICENCES = {
    "CC-BY-4.0": "cc-by-4.0",
    "CC-BY-SA-4.0": "cc-by-sa-4.0",
    "CC-BY-NC-4.0": "cc-by-nc-4.0",
    "CC0-1.0": "cc0-1.0",
    "ODbL-1.0": "odbl",
}
TASK_CATEGORIES = ("robotics", "reinforcement-learning")
TAGS = (
    "navigation",
    "human-navigation",
    "inverse-reinforcement-learning",
    "curriculum-learning",
    "virtual-reality",
    "mcap",
    "ros2",
)
_SIZES = ((1_000, "n<1K"), (10_000, "1K<n<10K"), (100_000, "10K<n<100K"), (1_000_000, "100K<n<1M"))


def size_category(count: int) -> str:
    """The Hub's size category of ``count`` examples (here: episodes)."""
    return next((name for limit, name in _SIZES if count < limit), "n>1M")


def _list(key: str, values: tuple[str, ...] | list[str]) -> str:
    return f"{key}:\n" + "".join(f"- {json.dumps(v)}\n" for v in values)


def front_matter(*, title: str, licence: str, episodes: int, extra_tags: tuple[str, ...] = ()) -> str:
    """``---`` YAML ``---`` to put before the card's Markdown."""
    tags = [*TAGS, *(t for t in extra_tags if t not in TAGS)]
    return (
        "---\n"
        f"pretty_name: {json.dumps(title)}\n"
        f"license: {HUB_LICENCES[licence]}\n"
        + _list("task_categories", TASK_CATEGORIES)
        + _list("size_categories", [size_category(episodes)])
        + _list("tags", tags)
        + "---\n\n"
    )
