"""The Foxglove layout refers only to topics the episodes (or its own scripts) provide."""

from __future__ import annotations

import json
from pathlib import Path

from stages.common.io.episode_io import CHANNELS
from stages.handoff.foxglove_layout import PATH_SCRIPTS, layout
from stages.handoff.rosbag2 import EPISODE_TOPIC, TOPICS


def _panels(tree: object) -> list[str]:
    if isinstance(tree, str):
        return [tree]
    assert isinstance(tree, dict)
    return _panels(tree["first"]) + _panels(tree["second"])


def test_layout_shows_room_path_stimulus_and_metadata(rosbag_bundle: Path) -> None:
    doc = json.loads((rosbag_bundle / "foxglove" / "layout.json").read_text())
    assert doc == json.loads(json.dumps(layout(10.0)))
    panels = _panels(doc["layout"])
    assert panels == ["3D!room", "RawMessages!episode", "RawMessages!raw"]
    assert set(panels) == set(doc["configById"])
    three_d = doc["configById"]["3D!room"]
    assert three_d["followTf"] == "room"
    mcap_topics = {topic for topic, _, _ in CHANNELS}
    bag_topics = {t.name for t in TOPICS.values()} | {EPISODE_TOPIC.name}
    shown = set(three_d["topics"])
    assert {"/scene", "/participant/pose", "/stimulus/pose"} <= shown
    assert shown - mcap_topics == set(PATH_SCRIPTS), "anything else is drawn by the layout's scripts"
    assert shown - set(PATH_SCRIPTS) <= bag_topics
    assert doc["configById"]["RawMessages!episode"]["topicPath"] in bag_topics
    assert doc["configById"]["RawMessages!raw"]["topicPath"] in mcap_topics & bag_topics
    scripts = {node["name"]: node["sourceCode"] for node in doc["userNodes"].values()}
    for output, source in PATH_SCRIPTS.items():
        code = scripts[output.rsplit("/", 1)[1]]
        assert f'export const inputs = ["{source}"];' in code and f'export const output = "{output}";' in code


def test_layout_scales_with_the_room() -> None:
    small, large = layout(4.0), layout(30.0)
    assert small["configById"]["3D!room"]["layers"]["grid"]["size"] == 4
    assert (
        large["configById"]["3D!room"]["cameraState"]["distance"]
        > small["configById"]["3D!room"]["cameraState"]["distance"]
    )
