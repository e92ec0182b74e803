"""A new pseudonym key renames the people (and so reorders the manifest); it must not change the model."""

from __future__ import annotations

import hashlib
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from stages.common.nav.mdp import Grid
from stages.train import TrainConfig, train_on_demos
from stages.train.demos import Demo, content_digest, content_order
from stages.train.stats import ratio_ci
from stages.train.synthetic import synthetic_demos


def _study(n_people: int = 5) -> list[Demo]:
    grid = Grid((8.0, 8.0), 0.4)
    demos = synthetic_demos(np.random.default_rng(7), 4 * n_people, grid, n_participants=n_people)
    # each person in a layout of their own: the layout id is content (the goals), not the name
    return [replace(d, info={**d.info, "layout": "L" + d.participant[-1]}) for d in demos]


def _rekey(demos: list[Demo], key: str) -> list[Demo]:
    """The same episodes under another key: new pseudonyms, in the order a manifest of them would list."""
    people = {d.participant for d in demos}
    name = {p: "p-" + hashlib.sha256((key + p).encode()).hexdigest()[:12] for p in people}
    out = [
        replace(d, participant=name[d.participant], episode_id=name[d.participant] + d.episode_id[-5:])
        for d in demos
    ]
    return sorted(out, key=lambda d: d.episode_id)


def _config(out: Path) -> TrainConfig:
    return TrainConfig(
        out / "ds",
        out,
        curriculum="best-first",
        epochs=2,
        folds=3,
        horizon=30,
        batch_size=4,
        hidden=(16, 16),
        bc_epochs=2,
        progress=False,
        workers=1,
    )


def test_another_key_trains_the_same_model_and_reports_the_same_figures(tmp_path: Path) -> None:
    demos = _study()
    a, b = _rekey(demos, "key-a"), _rekey(demos, "key-b")
    assert [d.participant for d in a] != [d.participant for d in b]  # another order of the same episodes
    grid = a[0].grid or Grid((8.0, 8.0), 0.4)
    ra = train_on_demos(_config(tmp_path / "a"), a, grid, None)
    rb = train_on_demos(_config(tmp_path / "b"), b, grid, None)
    assert (tmp_path / "a" / "model.npz").read_bytes() == (tmp_path / "b" / "model.npz").read_bytes()
    assert (tmp_path / "a" / "bc.npz").read_bytes() == (tmp_path / "b" / "bc.npz").read_bytes()
    for section in ("models", "paired", "best_rule"):
        assert ra.metrics["cv"][section] == rb.metrics["cv"][section], section
    # the final model's epoch choosers are the same people under their other names
    records = [json.loads((tmp_path / x / "run.json").read_text())["training"] for x in "ab"]
    held = [r["held_out_participants"] for r in records]
    assert held[0] and set(held[0]).isdisjoint(held[1])  # renamed ...
    pairs = zip((a, b), held, strict=True)
    digests = [{content_digest(d) for d in x if d.participant in h} for x, h in pairs]
    assert digests[0] == digests[1]  # ... but the same episodes


def test_content_order_ignores_names_and_manifest_order() -> None:
    demos = _study()
    a, b = content_order(_rekey(demos, "x")), content_order(_rekey(demos, "y")[::-1])
    assert [content_digest(d) for d in a] == [content_digest(d) for d in b]
    assert len({content_digest(d) for d in a}) == len(a)


def test_the_interval_resamples_people_by_their_figures_not_their_names() -> None:
    values = {"p-a": (3.0, 4.0), "p-b": (1.0, 5.0), "p-c": (7.0, 6.0), "p-d": (2.0, 2.0)}
    renamed = dict(zip(("p-z", "p-y", "p-x", "p-w"), values.values(), strict=True))

    def ci(people: dict[str, tuple[float, float]]) -> object:
        num = {p: v[0] for p, v in people.items()}
        den = {p: v[1] for p, v in people.items()}
        return ratio_ci(num, den, np.random.default_rng(0))

    assert ci(values) == ci(renamed)
