"""Ingest of the simulator's output (both DeFINE builds): goals resolved agree with the ground truth."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from stages.common.io.episode_io import read_episode, read_manifest
from stages.common.nav.stimulus import FlySpec, fly_path, fly_seed
from stages.ingest import IngestConfig, run
from stages.simulate import SimulateConfig
from stages.simulate import run as simulate
from stages.verify import verify_dataset


def test_simulated_mixed_study_round_trip(tmp_path: Path) -> None:
    raw, truth = tmp_path / "raw", tmp_path / "truth.json"
    simulate(
        SimulateConfig(
            out=raw,
            truth_out=truth,
            participants=3,
            seed=3,
            build="mixed",
            n_training=3,
            n_testing=3,
            strategy="mixed",
            progress=False,
        )
    )
    (tmp_path / "key").write_text("a" * 64)
    result = run(
        IngestConfig(raw=raw, out=tmp_path / "ds", key=tmp_path / "key", truth=truth, progress=False)
    )
    manifest = read_manifest(tmp_path / "ds")
    assert result.episodes == 18 and manifest["rejected"] == [] and manifest["ground_truth"] is True
    metas = [read_episode(tmp_path / "ds" / e["path"]).meta for e in manifest["episodes"]]
    assert {m["source_format"] for m in metas} == {"define-4col", "define-6col"}
    assert {m["scoring_method"] is None for m in metas} == {True, False}
    resolved = [m for m in metas if m["active_goal"] is not None]
    assert len(resolved) >= 15
    assert all(m["active_goal"] == m["true_goal"] for m in resolved)
    # the truth's strategies, one per person (three people: all three dealt), and their points joined
    people = {m["participant"]: m["true_strategy"] for m in metas}
    assert sorted(people.values()) == ["centre", "first", "near"]
    assert all(len(m["true_strategy_point"]) == 2 for m in metas)
    assert all(m["true_strategy_point"] == m["true_goal"] for m in metas if m["true_strategy"] == "centre")
    # every participant their own layout and room, read from the session's own settings files
    for who in people:
        mine = [m for m in metas if m["participant"] == who]
        assert len({m["layout"] for m in mine}) == 1 and 6 <= mine[0]["room_size"][0] <= 12
    assert len({m["layout"] for m in metas}) == 3
    raw_rooms = sorted(json.loads(p.read_text())["room_size"] for p in raw.rglob("environmentSettings.json"))
    rooms = {json.dumps([float(v) for v in r]) for r in raw_rooms}
    assert {json.dumps(m["room_size"]) for m in metas} == rooms
    assert verify_dataset(tmp_path / "ds").findings == ()


def test_ingest_writes_the_fly_the_simulated_participant_saw(tmp_path: Path) -> None:
    """Same seed on both sides: the episode's stimulus is the simulator's fly at the logged row times;
    no row of the simulator's files is dropped or repaired."""
    raw, truth = tmp_path / "raw", tmp_path / "truth.json"
    simulate(
        SimulateConfig(
            out=raw, truth_out=truth, participants=2, seed=5, n_training=2, n_testing=2, progress=False
        )
    )
    (tmp_path / "key").write_text("b" * 64)
    run(IngestConfig(raw=raw, out=tmp_path / "ds", key=tmp_path / "key", progress=False))
    manifest = read_manifest(tmp_path / "ds")
    assert manifest["rejected"] == [] and len(manifest["episodes"]) == 8
    for entry in manifest["episodes"]:
        ep = read_episode(tmp_path / "ds" / entry["path"])
        meta = ep.meta
        assert meta["rows"]["dropped"] == {} and meta["rows"]["repaired"] == {}
        assert meta["rows"]["kept"] == meta["rows"]["source"] == meta["stimulus"]["rows"] == len(ep.t)
        t_raw = _raw_times(raw, meta["trial"], ep.xy)
        stim = meta["stimulus"]
        spec = FlySpec(
            stim["radius"], stim["speed"], stim["offset"], stim["offset_step"], *stim["height_range"]
        )
        shown = range(len(meta["goals"])) if meta["block_name"] == "training" else [meta["active_goal_index"]]
        assert ep.fly_goals == tuple(shown)  # every fly the simulated person was shown, in goal order
        for goal, (t, xy) in zip(ep.fly_goals, ep.flies, strict=True):
            seed = fly_seed(meta["scenario"], meta["session"], meta["trial"], goal, float(t_raw[0]))
            seen = fly_path(float(t_raw[0]), 121.0, tuple(meta["goals"][goal]), spec, seed).at(t_raw)
            np.testing.assert_allclose(xy, seen.xy, atol=1e-6)
            np.testing.assert_array_equal(t, ep.t)
            if goal == meta["active_goal_index"]:
                np.testing.assert_allclose(ep.stimulus_xy, seen.xy, atol=1e-6)


def _raw_times(raw: Path, trial: int, xy: np.ndarray) -> np.ndarray:
    """The raw ``time`` column of the movement file this episode came from (matched by its positions)."""
    for movement in sorted(raw.glob(f"*_keyboard/*/S001/player_movement_T{trial:03d}.csv")):
        rows = np.loadtxt(movement, delimiter=",", skiprows=1, usecols=(0, 1, 2), ndmin=2)
        if rows.shape[0] == xy.shape[0] and np.allclose(rows[:, 1:], xy):
            return rows[:, 0]
    raise AssertionError(f"no movement file of trial {trial} matches the episode")
