"""The Foxglove layouts refer only to topics their form of the episodes (or their own scripts) provide."""

from __future__ import annotations

import json
from pathlib import Path

from mcap.reader import make_reader

from stages.common.io.episode_io import CHANNELS
from stages.handoff.foxglove_layout import LAYOUT_FILES, PATH_SCRIPTS, layout
from stages.handoff.rosbag2 import EPISODE_TOPIC, TOPICS


def _panels(tree: object) -> list[str]:
    if isinstance(tree, str):
        return [tree]
    assert isinstance(tree, dict)
    return _panels(tree["first"]) + _panels(tree["second"])


def _check(doc: dict, form: str, topics: set[str]) -> dict[str, str]:
    """The layout of one form draws and shows only topics of that form (or of its own scripts)."""
    panels = _panels(doc["layout"])
    assert panels == ["3D!room", "RawMessages!episode", "RawMessages!raw"]
    assert set(panels) == set(doc["configById"])
    three_d = doc["configById"]["3D!room"]
    assert three_d["followTf"] == "room"
    shown = set(three_d["topics"])
    assert {"/scene", "/participant/pose", "/stimulus/pose"} <= shown
    assert shown - topics == set(PATH_SCRIPTS), "anything else is drawn by the layout's scripts"
    assert doc["configById"]["RawMessages!episode"]["topicPath"] == "/episode" and "/episode" in topics
    assert doc["configById"]["RawMessages!raw"]["topicPath"] in topics
    scripts = {node["name"]: node["sourceCode"] for node in doc["userNodes"].values()}
    for output, source in PATH_SCRIPTS.items():
        code = scripts[output.rsplit("/", 1)[1]]
        assert f'export const inputs = ["{source}"];' in code and f'export const output = "{output}";' in code
        assert f"{form} form" in code
    return scripts


def test_each_form_has_a_layout_whose_panels_work_on_it(rosbag_bundle: Path) -> None:
    mcap_doc = json.loads((rosbag_bundle / LAYOUT_FILES["mcap"]).read_text())
    bag_doc = json.loads((rosbag_bundle / LAYOUT_FILES["rosbag2"]).read_text())
    assert not (rosbag_bundle / "foxglove" / "layout.json").exists()
    assert mcap_doc == json.loads(json.dumps(layout(10.0, "mcap")))
    mcap_scripts = _check(mcap_doc, "mcap", {topic for topic, _, _ in CHANNELS})
    bag_scripts = _check(bag_doc, "rosbag2", {t.name for t in TOPICS.values()} | {EPISODE_TOPIC.name})
    # foxglove.PoseInFrame has timestamp/frame_id at the top; geometry_msgs/PoseStamped has them in header
    for code in mcap_scripts.values():
        assert "message.timestamp" in code and "header" not in code
    for code in bag_scripts.values():
        assert "message.header.stamp" in code and "message.header.frame_id" in code
        assert "message.timestamp" not in code


def test_the_mcap_layout_s_metadata_panel_has_its_channel(rosbag_bundle: Path) -> None:
    episode = sorted((rosbag_bundle / "episodes").iterdir())[0]
    with episode.open("rb") as handle:
        messages = [(c.topic, json.loads(m.data)) for _, c, m in make_reader(handle).iter_messages()]
    (message,) = [m for topic, m in messages if topic == "/episode"]
    assert json.loads(message["metadata_json"])["episode_id"] == episode.stem == message["episode_id"]


def test_layout_scales_with_the_room() -> None:
    small, large = layout(4.0), layout(30.0)
    assert small["configById"]["3D!room"]["layers"]["grid"]["size"] == 4
    assert (
        large["configById"]["3D!room"]["cameraState"]["distance"]
        > small["configById"]["3D!room"]["cameraState"]["distance"]
    )
