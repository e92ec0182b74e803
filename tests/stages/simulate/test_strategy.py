"""Strategies (``--strategy``): where each reading of the fly takes a person, what the truth says they
meant, that people end where they meant (not where the circle rule says), and that no raw file tells."""

from __future__ import annotations

import json
import math
import statistics
from pathlib import Path

import numpy as np
import pytest

from stages.simulate import SimulateResult
from stages.simulate.errors import SimulateConfigError
from stages.simulate.strategy import STRATEGIES, Strategy, assign_strategies
from tests.stages.simulate.conftest import simulate
from tests.stages.simulate.helpers import movement, sessions

SMALL = {"participants": 4, "n_training": 8, "n_testing": 0}


def test_targets_on_the_believed_circle() -> None:
    angles = np.linspace(0.0, 2.0, 12)
    seen = np.column_stack((1.0 + 0.8 * np.cos(angles), 2.0 + 0.8 * np.sin(angles)))
    centre, here = (1.0, 2.0), (1.0, -3.0)
    assert Strategy("centre").target(centre, seen, here) == centre
    assert Strategy("near").target(centre, seen, here) == pytest.approx((1.0, 1.2))  # the near side
    assert Strategy("first", anchor=1.0).target(centre, seen, here) == pytest.approx(tuple(seen[0]))
    halfway = Strategy("first", anchor=0.5).target(centre, seen, here)
    assert halfway == pytest.approx(((seen[0, 0] + 1.0) / 2, (seen[0, 1] + 2.0) / 2))
    goal = (3.0, -4.0)
    assert Strategy("near").intended(goal, 0.75, (3.0, 0.0), None) == pytest.approx((3.0, -3.25))
    assert Strategy("first", 0.8).intended(goal, 0.75, None, (3.0, -5.0)) == pytest.approx((3.0, -4.8))
    assert Strategy("near").intended(goal, 0.75, None, None) == goal  # never read the fly: the goal
    with pytest.raises(SimulateConfigError, match="strategy 'far'"):
        Strategy("far")


def test_mixed_deals_every_strategy_from_the_seed() -> None:
    dealt = [s.name for s in assign_strategies("mixed", 15, np.random.default_rng(0))]
    assert sorted(dealt) == sorted(list(STRATEGIES) * 5)
    assert dealt == [s.name for s in assign_strategies("mixed", 15, np.random.default_rng(0))]
    assert dealt != [s.name for s in assign_strategies("mixed", 15, np.random.default_rng(1))]
    anchors = [s.anchor for s in assign_strategies("first", 15, np.random.default_rng(0))]
    assert all(0.7 <= a <= 1.0 for a in anchors) and len(set(anchors)) == 15
    assert {s.anchor for s in assign_strategies("near", 3, np.random.default_rng(0))} == {1.0}
    with pytest.raises(SimulateConfigError, match="--strategy 'all'"):
        assign_strategies("all", 3, np.random.default_rng(0))


@pytest.fixture(scope="module")
def by_strategy(tmp_path_factory: pytest.TempPathFactory) -> dict[str, SimulateResult]:
    base = tmp_path_factory.mktemp("strategies")
    return {name: simulate(base / name, strategy=name, **SMALL) for name in ("centre", "near", "mixed")}


def _ends(result: SimulateResult) -> list[tuple[str, float, float]]:
    """``(strategy, distance to the goal, distance to the strategy point)`` of every trial's last row."""
    truth = {
        (t["experiment"], t["ppid"], t["trial"]): t
        for t in json.loads(result.truth_out.read_text())["trials"]
    }
    out = []
    for session in sessions(result.out):
        for trial in range(1, SMALL["n_training"] + 1):
            last = movement(session, trial)[-1]
            end = (float(last["pos_x"]), float(last["pos_z"]))
            item = truth[(session.parts[-3], session.parts[-2], trial)]
            out.append(
                (item["strategy"], math.dist(end, item["goal"]), math.dist(end, item["strategy_point"]))
            )
    return out


def test_near_people_end_where_they_meant_not_at_the_centre(by_strategy: dict[str, SimulateResult]) -> None:
    near = _ends(by_strategy["near"])
    to_goal = statistics.median(d for _, d, _ in near)
    to_point = statistics.median(p for _, _, p in near)
    assert to_point < 0.5 < to_goal and to_goal - to_point > 0.25, (to_goal, to_point)
    centre = _ends(by_strategy["centre"])
    assert all(d == p for _, d, p in centre)  # their point is the goal
    assert {s for s, _, _ in _ends(by_strategy["mixed"])} <= set(STRATEGIES)  # 4 people: some of the 3


def test_the_person_is_the_same_whatever_their_strategy(by_strategy: dict[str, SimulateResult]) -> None:
    """Same seed: the same people, rooms, layouts, details; only the movement (and what follows) differs,
    and no raw file names or holds the strategy."""
    centre, near = (sessions(by_strategy[n].out) for n in ("centre", "near"))
    assert [s.relative_to(by_strategy["centre"].out) for s in centre] == [
        s.relative_to(by_strategy["near"].out) for s in near
    ]
    for a, b in zip(centre, near, strict=True):
        for name in ("scenarioSettings.json", "environmentSettings.json", "participant_details.json"):
            assert (a / name).read_bytes() == (b / name).read_bytes()
        assert (a / "player_movement_T001.csv").read_bytes() != (b / "player_movement_T001.csv").read_bytes()
    for result in by_strategy.values():
        for path in (p for p in Path(result.out).rglob("*") if p.is_file()):
            data = path.read_bytes().lower()
            assert b"strateg" not in data and b"anchor" not in data, path


def test_mixed_reruns_are_byte_identical(tmp_path: Path) -> None:
    tiny = {"participants": 3, "n_training": 2, "n_testing": 1, "strategy": "mixed", "seed": 11}
    runs = [simulate(tmp_path / name, **tiny) for name in ("a", "b")]
    trees = [
        {p.relative_to(r.out): p.read_bytes() for p in Path(r.out).rglob("*") if p.is_file()} for r in runs
    ]
    assert trees[0] == trees[1] and runs[0].truth_out.read_bytes() == runs[1].truth_out.read_bytes()
    dealt = [t["strategy"] for t in json.loads(runs[0].truth_out.read_text())["trials"]]
    assert sorted(set(dealt)) == sorted(STRATEGIES)  # three people: one of each
