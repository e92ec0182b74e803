"""Grids from inline text, JSON text and files; every mistake named with its fix."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from stages.sweep import SweepGrid, parse_grid
from stages.sweep.errors import GridError
from stages.sweep.grid import grid_from_mapping, grid_to_mapping
from stages.sweep.plan import points


def test_inline_grid_axes_and_settings() -> None:
    grid = parse_grid(
        "tiers=data,3,10/20; seeds=0,2; curricula=none,best-first; stimulus=centre,causal; folds=2; "
        "hidden=[64,64]"
    )
    assert grid.tiers == (None, 3, (10, 20))
    assert grid.seeds == (0, 2)
    assert grid.curricula == ("none", "best-first")
    assert grid.features == ("sightings",)
    assert grid.stimulus == ("centre", "causal")
    assert grid.train == (("folds", 2), ("hidden", (64, 64)))
    assert grid.size == 3 * 2 * 2 * 1 * 2


def test_feature_alias_is_the_kind_it_names() -> None:
    assert parse_grid("features=default,position").features == ("sightings", "position")
    assert parse_grid("features=relative").features == ("circle",)  # the circle kind's former name
    with pytest.raises(GridError, match=r"grid axis 'features' repeats a value: \['circle', 'circle'\]"):
        parse_grid("features=circle,relative")


def test_json_text_file_and_round_trip(tmp_path: Path) -> None:
    doc = {
        "tiers": [3, [5, 9]],
        "seeds": [1],
        "features": ["position", "full"],
        "stimulus": ["centre"],
        "train": {"lr": 0.01, "folds": 3},
    }
    path = tmp_path / "grid.json"
    path.write_text(json.dumps(doc))
    from_file, from_text = parse_grid(str(path)), parse_grid(json.dumps(doc))
    assert from_file == from_text
    assert from_file.tiers == (3, (5, 9))
    assert from_file.train == (("folds", 3), ("lr", 0.01))
    assert grid_from_mapping(grid_to_mapping(from_file), "again") == from_file


def test_points_are_the_product_in_table_order() -> None:
    grid = SweepGrid(
        tiers=(2, 3),
        seeds=(0, 1),
        curricula=("none",),
        features=("circle", "position"),
        stimulus=("causal", "centre"),
    )
    names = [p.name for p in points(grid)]
    assert len(names) == len(set(names)) == grid.size == 16
    assert names[:5] == [
        "tiers-2_circle_causal_none_seed-0",
        "tiers-2_circle_causal_none_seed-1",
        "tiers-2_circle_centre_none_seed-0",
        "tiers-2_circle_centre_none_seed-1",
        "tiers-2_position_causal_none_seed-0",
    ]
    assert points(SweepGrid(tiers=((10, 20),)))[0].name == "tiers-e10-20_sightings_causal_best-first_seed-0"
    assert points(grid)[2].settings() == {
        "seed": 0,
        "curriculum": "none",
        "features": "circle",
        "stimulus": "centre",
    }


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("seeds=0,0", "repeats a value"),
        ("curricula=random", r"curricula \['random'\]: use some of best-first, worst-first, none"),
        ("features=colour", "use some of default, sightings, circle, relative, full, position"),
        ("stimulus=goal", r"grid stimulus \['goal'\]: use some of causal, centre"),
        ("tiers=0", "a tier count must be 1-100"),
        ("tiers=20/10", "edges must be ascending"),
        ("tiers=three", "use data, a tier count"),
        ("seeds=a", "give integers"),
        ("seeds=0;seeds=1", "given twice"),
        ("seeds=-1", "non-negative"),
        (
            "seed=3",
            r"\['seed'\] are set by the sweep; use the axes tiers, seeds, curricula, features, stimulus",
        ),
        ("out=/tmp/x", r"\['out'\] are set by the sweep"),
        ("executor=ray", r"\['executor'\] are set by the sweep"),
        ("seeds=0;epochs", "write name=value"),
        ("just words", "neither a grid file nor inline axes"),
        ('{"seeds": 1}', "'seeds' must be a list"),
        (
            '{"colours": [1]}',
            r"unknown grid keys \['colours'\]; use tiers, seeds, curricula, features, stimulus",
        ),
        ('{"seeds": [0', "not valid JSON"),
    ],
)
def test_bad_grids_are_named(text: str, match: str) -> None:
    with pytest.raises(GridError, match=match):
        parse_grid(text)


def test_missing_or_broken_grid_file(tmp_path: Path) -> None:
    with pytest.raises(GridError, match=r"missing.json: cannot read the grid file"):
        parse_grid(str(tmp_path / "missing.json"))
    bad = tmp_path / "bad.json"
    bad.write_text("{nope")
    with pytest.raises(GridError, match=r"bad.json: not a JSON grid"):
        parse_grid(str(bad))
