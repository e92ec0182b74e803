"""Every JSON Schema any MCAP of ours embeds passes the rules of Foxglove's parser (``parseJsonSchema.ts``).

The port in :mod:`stages.verify.foxglove_parse` is checked against the parser's behaviour first (the error
Foxglove gave on version 1's ``foxglove.SceneUpdate``, the shapes it takes and refuses), then applied to
the Schema records of real files: an episode, a Go1 validation recording, and a bundle's episodes and
bags.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

import schemas
from stages.common.io.episode_io import CHANNELS, encode_episode
from stages.handoff import HandoffConfig
from stages.handoff import run as handoff
from stages.validate_go1.episode import EpisodeResult, Trace
from stages.validate_go1.recorder import CHANNELS as GO1_CHANNELS
from stages.validate_go1.recorder import encode_run
from stages.validate_go1.scenarios import Scenario
from stages.verify.foxglove_parse import FoxgloveSchemaError, foxglove_parse, foxglove_problem
from tests.stages.common.io.test_episode_io import _data
from tests.stages.handoff.tiny_dataset import make_dataset

TIME = {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}}


def _embedded(blob: bytes) -> dict[str, tuple[str, bytes]]:
    """``{schema name: (encoding, data)}`` of every Schema record in an MCAP file's bytes."""
    import io  # noqa: PLC0415

    summary = make_reader(io.BytesIO(blob)).get_summary()
    assert summary is not None
    return {s.name: (s.encoding, s.data) for s in summary.schemas.values()}


def _assert_foxglove_parses(found: dict[str, tuple[str, bytes]]) -> None:
    import json  # noqa: PLC0415

    jsonschemas = {n: d for n, (enc, d) in found.items() if enc == "jsonschema"}
    assert jsonschemas, "no JSON Schema embedded: the check would prove nothing"
    for name, data in jsonschemas.items():
        assert foxglove_problem(json.loads(data), name) is None, name


def test_the_port_gives_foxglove_s_error_on_version_1_scene_update() -> None:
    with_refs = {
        "type": "object",
        "$defs": {"time": TIME},
        "properties": {
            "deletions": {
                "type": "array",
                "items": {"type": "object", "properties": {"timestamp": {"$ref": "#/$defs/time"}}},
            }
        },
    }
    with pytest.raises(FoxgloveSchemaError, match=r"^Unsupported type undefined for deletions.timestamp$"):
        foxglove_parse(with_refs, "foxglove.SceneUpdate")


@pytest.mark.parametrize(
    ("prop", "error"),
    [
        ({"type": ["string", "null"]}, 'Unsupported type \\["string","null"\\] for f'),
        ({"type": "null"}, 'Unsupported type "null" for f'),
        ({"enum": ["a", "b"]}, "Unsupported type undefined for f"),
        ({"oneOf": [{"const": "a"}]}, "oneOf alternatives must have number values"),
        ({"type": "array", "items": {"type": "array", "items": {"type": "number"}}}, "for array item f"),
        ({"type": "object"}, "no properties"),
        ({"type": "string", "contentEncoding": "base16"}, "Unsupported contentEncoding"),
    ],
)
def test_the_port_refuses_what_foxglove_refuses(prop: dict[str, object], error: str) -> None:
    with pytest.raises(FoxgloveSchemaError, match=error):
        foxglove_parse({"type": "object", "properties": {"f": prop}}, "t")


def test_the_port_takes_foxglove_s_published_shapes() -> None:
    schema = {
        "type": "object",
        "properties": {
            "timestamp": TIME,
            "kind": {"oneOf": [{"title": "A", "const": 0}, {"title": "B", "const": 1}]},
            "data": {"type": "string", "contentEncoding": "base64"},
            "points": {"type": "array", "items": {"type": "object", "properties": {"x": {"type": "number"}}}},
            "flags": {"type": "array", "items": {"type": "boolean"}},
        },
    }
    types = foxglove_parse(schema, "m")
    assert types["m"] == [
        ("timestamp", "m.timestamp"),
        ("kind", "uint32 (enum)"),
        ("data", "uint8[]"),
        ("points", "m.points[]"),
        ("flags", "bool[]"),
    ]
    assert types["m.points"] == [("x", "float64")]
    broken = copy.deepcopy(schema)
    broken["type"] = ["object"]
    assert foxglove_problem(broken, "m") == 'Expected "type": "object" for schema m, got ["object"]'


def test_every_schema_a_writer_registers_parses_and_has_no_reference() -> None:
    names = {name for _, name, _ in CHANNELS} | {name for _, name in GO1_CHANNELS}
    assert {"foxglove.SceneUpdate", "miracle.Episode", "miracle.VelocityCommand"} <= names
    for name in sorted(names):
        assert b"$ref" not in schemas.schema_bytes(name) and b"$defs" not in schemas.schema_bytes(name)
        assert foxglove_problem(schemas.load_schema(name), name) is None, name


def test_schemas_embedded_in_an_episode_parse() -> None:
    found = _embedded(encode_episode(_data()))
    assert set(found) == {name for _, name, _ in CHANNELS}
    _assert_foxglove_parses(found)


def test_schemas_embedded_in_a_go1_recording_parse() -> None:
    scenario = Scenario("t", (10.0, 10.0), (0.0, 0.0, 0.0), goal=(2.5, 0.0), light=(2.5, 0.15, 0.6))
    result = EpisodeResult(
        scenario="t", controller="policy", outcome="success", sim_time_s=1.0, time_to_goal_s=1.0,
        path_length_m=2.5, shortest_m=2.5, spl=1.0, final_distance_m=0.1, wall_contacts=0,
        approach_fraction=0.1, search_fraction=0.0, plan_fraction=0.9, plans=1, wall_time_s=0.5,
        real_time_factor=2.0,
    )  # fmt: skip
    trace = Trace(
        pose=[(0.0, 0.0, 0.0, 0.3, 0.0), (0.05, 0.01, 0.0, 0.3, 0.0)],
        commands=[(0.0, 0.2, 0.0, 0.0, "follow")],
        readings=[(0.0, True, 0.0, 2.5)],
        plan_times=[0.0],
    )
    found = _embedded(encode_run(scenario, result, trace, [np.array([[0.0, 0.0], [1.0, 0.0]])]))
    assert set(found) == {name for _, name in GO1_CHANNELS}
    _assert_foxglove_parses(found)


def test_schemas_embedded_in_every_mcap_of_a_bundle_parse(tmp_path: Path) -> None:
    dataset = make_dataset(tmp_path / "dataset", {"training": 1, "test": 2})
    bundle = tmp_path / "bundle"
    handoff(HandoffConfig(dataset, bundle, formats=("rosbag2",), progress=False))
    files = sorted(bundle.rglob("*.mcap"))
    episodes = [f for f in files if f.parent.name == "episodes"]
    bags = [f for f in files if f.parent.parent.name == "rosbag2"]
    assert episodes and len(bags) == len(episodes) and len(files) == len(episodes) + len(bags)
    for path in episodes:
        _assert_foxglove_parses(_embedded(path.read_bytes()))
    for (
        path
    ) in bags:  # rosbag2 embeds ROS 2 message definitions, which Foxglove reads with its ros2msg parser
        assert {enc for enc, _ in _embedded(path.read_bytes()).values()} == {"ros2msg"}
