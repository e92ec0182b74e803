"""The rosbag2 form: standard ROS 2 types where they fit, the project's messages where not."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from ruamel.yaml import YAML

from stages.common.io.episode_io import read_episode
from stages.handoff import ros_convert
from stages.handoff.errors import BundleError
from stages.handoff.rosbag2 import write_bag
from stages.handoff.rosmsgs import ament_package_files, msg_definitions, typestore


def _messages(bag: Path) -> dict[str, list[Any]]:
    out: dict[str, list[Any]] = {}
    with AnyReader([bag]) as reader:
        for connection, _, raw in reader.messages():
            out.setdefault(connection.topic, []).append(reader.deserialize(raw, connection.msgtype))
        types = {c.topic: c.msgtype for c in reader.connections}
    assert types == {
        "/episode": "miracle_msgs/msg/Episode",
        "/tf_static": "tf2_msgs/msg/TFMessage",
        "/clock": "rosgraph_msgs/msg/Clock",
        "/tf": "tf2_msgs/msg/TFMessage",
        "/scene": "visualization_msgs/msg/MarkerArray",
        "/participant/pose": "geometry_msgs/msg/PoseStamped",
        "/participant/raw": "miracle_msgs/msg/RawRow",
        "/stimulus/pose": "geometry_msgs/msg/PoseStamped",
        "/participant/path": "nav_msgs/msg/Path",
    }
    return out


def test_bag_carries_the_episode(tiny_dataset: Path, tmp_path: Path) -> None:
    episode = sorted((tiny_dataset / "episodes").iterdir())[0]
    summary = write_bag(episode, tmp_path / "bag", tier=1)
    msgs = _messages(tmp_path / "bag")
    ep = read_episode(episode)
    assert summary.messages["/participant/pose"] == len(ep.t)
    info = msgs["/episode"][0]
    assert (info.participant, info.trial, info.block_name, info.tier) == (
        "p-0123456789ab",
        1,
        "training",
        "1",
    )
    assert json.loads(info.metadata_json) == {**ep.meta, "tier": 1}  # the manifest's tier, in both places
    tf = msgs["/tf_static"][0].transforms[0]
    assert (tf.header.frame_id, tf.child_frame_id, tf.transform.rotation.w) == ("world", "room", 1.0)
    markers = msgs["/scene"][0].markers
    kinds = {(m.ns, m.type) for m in markers}
    assert kinds == {("walls", 1), ("goals", 3), ("start", 0)}  # CUBE, CYLINDER, ARROW
    assert sum(m.ns == "walls" for m in markers) == 4
    raw = msgs["/participant/raw"][3]
    assert raw.columns == ["time", "pos_x", "pos_z", "rot_y", "Sound On", "Lights On"]
    assert raw.values[0] == "0.150" and raw.row_index == 4
    path = msgs["/participant/path"][0]
    assert len(path.poses) == len(ep.t) and path.poses[-1].pose.position.y == pytest.approx(ep.xy[-1, 1])
    stim = msgs["/stimulus/pose"][5].pose.position
    assert (stim.x, stim.y, stim.z) == pytest.approx((*ep.stimulus_xy[5], 1.5))
    yaml = YAML(typ="safe").load((tmp_path / "bag" / "metadata.yaml").read_text())
    info = yaml["rosbag2_bagfile_information"]
    assert info["storage_identifier"] == "mcap"
    assert json.loads(info["custom_data"]["miracle.episode"]) == {**ep.meta, "tier": 1}
    assert info["ros_distro"] == "jazzy"  # the types' distribution, as bundle.json says, not "rosbags"
    with (tmp_path / "bag" / "bag.mcap").open("rb") as handle:  # the storage's own copy of metadata.yaml
        (record,) = [r for r in make_reader(handle).iter_metadata() if r.name == "rosbag2"]
    assert "ros_distro: jazzy" in record.metadata["serialized_metadata"]


def test_bag_has_a_clock_from_zero_and_the_participant_as_a_tf_frame(
    tiny_dataset: Path, tmp_path: Path
) -> None:
    """Issue 20: a /clock topic (``ros2 bag play`` with sim time) and /tf room -> participant at every pose,
    besides the PoseStamped; time zero is the episode's first kept row (no wall-clock time)."""
    episode = sorted((tiny_dataset / "episodes").iterdir())[0]
    write_bag(episode, tmp_path / "bag", tier=1)
    ep = read_episode(episode)
    msgs = _messages(tmp_path / "bag")
    clock = [c.clock.sec + c.clock.nanosec / 1e9 for c in msgs["/clock"]]
    assert clock == pytest.approx(ep.t.tolist()) and clock[0] == 0.0
    transforms = [m.transforms[0] for m in msgs["/tf"]]
    assert {(t.header.frame_id, t.child_frame_id) for t in transforms} == {
        ("room", ros_convert.PARTICIPANT_FRAME)
    }
    xy = [[t.transform.translation.x, t.transform.translation.y] for t in transforms]
    assert np.allclose(xy, ep.xy)
    poses = msgs["/participant/pose"]
    assert [t.transform.rotation.z for t in transforms] == [p.pose.orientation.z for p in poses]
    assert [t.header.stamp for t in transforms] == [p.header.stamp for p in poses]


def test_an_untiered_bag_has_no_null_tier(tiny_dataset: Path, tmp_path: Path) -> None:
    episode = sorted((tiny_dataset / "episodes").iterdir())[1]
    write_bag(episode, tmp_path / "bag", tier=None)
    yaml = YAML(typ="safe").load((tmp_path / "bag" / "metadata.yaml").read_text())
    record = json.loads(yaml["rosbag2_bagfile_information"]["custom_data"]["miracle.episode"])
    assert "tier" not in record and _messages(tmp_path / "bag")["/episode"][0].tier == ""


def test_bag_is_deterministic(tiny_dataset: Path, tmp_path: Path) -> None:
    episode = sorted((tiny_dataset / "episodes").iterdir())[2]
    write_bag(episode, tmp_path / "a" / "bag", tier=None)
    write_bag(episode, tmp_path / "b" / "bag", tier=None)
    for name in ("metadata.yaml", "bag.mcap"):
        assert (tmp_path / "a" / "bag" / name).read_bytes() == (tmp_path / "b" / "bag" / name).read_bytes()


def test_existing_bag_folder_is_refused(tiny_dataset: Path, tmp_path: Path) -> None:
    (tmp_path / "bag").mkdir()
    with pytest.raises(BundleError, match="bag: cannot start a rosbag2 bag"):
        write_bag(sorted((tiny_dataset / "episodes").iterdir())[0], tmp_path / "bag", tier=None)


def _entity(**prims: Any) -> dict[str, Any]:
    zero = {"sec": 0, "nsec": 0}
    base = {
        k: [] for k in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models")
    }
    return {
        "timestamp": zero,
        "frame_id": "room",
        "id": "e",
        "lifetime": zero,
        "frame_locked": True,
        "metadata": [],
        **base,
        **prims,
    }


POSE = {"position": {"x": 1.0, "y": 2.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}
COLOUR = {"r": 1.0, "g": 0.0, "b": 0.0, "a": 1.0}


def test_lines_texts_and_spheres_have_marker_twins() -> None:
    points = [{"x": 0.0, "y": 0.0, "z": 0.0}, {"x": 1.0, "y": 0.0, "z": 0.0}]
    line = {
        "type": 1,
        "pose": POSE,
        "thickness": 0.1,
        "scale_invariant": False,
        "points": points,
        "color": COLOUR,
        "colors": [],
        "indices": [],
    }
    text = {
        "pose": POSE,
        "billboard": True,
        "font_size": 0.3,
        "scale_invariant": False,
        "color": COLOUR,
        "text": "end_1",
    }
    sphere = {"pose": POSE, "size": {"x": 0.2, "y": 0.2, "z": 0.2}, "color": COLOUR}
    update = {"deletions": [], "entities": [_entity(lines=[line], texts=[text], spheres=[sphere])]}
    markers = ros_convert.marker_array(update, "here").markers
    by_type = {m.type: m for m in markers}
    assert set(by_type) == {2, 4, 9}  # SPHERE, LINE_STRIP, TEXT_VIEW_FACING
    assert len(by_type[4].points) == 3, "a line loop is closed"
    assert by_type[9].text == "end_1" and by_type[9].scale.z == pytest.approx(0.3)
    assert [m.id for m in markers] == [0, 1, 2]


def test_primitives_without_a_twin_are_refused_not_dropped() -> None:
    model = {
        "pose": POSE,
        "scale": {"x": 1, "y": 1, "z": 1},
        "color": COLOUR,
        "override_color": False,
        "url": "",
        "media_type": "",
        "data": "",
    }
    with pytest.raises(BundleError, match="here: entity 'e' holds models"):
        ros_convert.marker_array({"deletions": [], "entities": [_entity(models=[model])]}, "here")
    cone = {
        "pose": POSE,
        "size": {"x": 1, "y": 1, "z": 1},
        "bottom_scale": 1.0,
        "top_scale": 0.0,
        "color": COLOUR,
    }
    with pytest.raises(BundleError, match="holds a cone"):
        ros_convert.marker_array({"deletions": [], "entities": [_entity(cylinders=[cone])]}, "here")


def test_project_messages_are_shipped_as_a_buildable_package() -> None:
    assert set(msg_definitions()) == {"Episode", "RawRow"}
    files = ament_package_files("0.1.0", "the lab")
    assert set(files) == {"package.xml", "CMakeLists.txt", "msg/Episode.msg", "msg/RawRow.msg"}
    assert (
        '"msg/RawRow.msg"' in files["CMakeLists.txt"] and "<name>miracle_msgs</name>" in files["package.xml"]
    )
    assert "miracle_msgs/msg/RawRow" in typestore().types


def test_shipped_msg_files_define_the_types_in_the_bags(rosbag_bundle: Path) -> None:
    store = get_typestore(Stores.ROS2_JAZZY)
    package = rosbag_bundle / "ros2" / "miracle_msgs" / "msg"
    for msg in sorted(package.iterdir()):
        assert msg.read_text() == (rosbag_bundle / "schemas" / "msg" / msg.name).read_text()
        store.register(get_types_from_msg(msg.read_text(), f"miracle_msgs/msg/{msg.stem}"))
    bag = sorted((rosbag_bundle / "rosbag2").iterdir())[0]
    with AnyReader([bag]) as reader:
        own = {c.msgtype: c.digest for c in reader.connections if c.msgtype.startswith("miracle_msgs/")}
    assert set(own) == {"miracle_msgs/msg/Episode", "miracle_msgs/msg/RawRow"}
    assert all(store.hash_rihs01(name) == digest for name, digest in own.items())
