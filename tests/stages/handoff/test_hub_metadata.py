"""What dataset hubs read from a bundle: the YAML front matter of README.md and ``croissant.json``."""

from __future__ import annotations

import json
import re
from pathlib import Path

from stages.handoff.croissant import CONFORMS_TO, MCAP_MEDIA_TYPE
from stages.handoff.front_matter import front_matter, size_category


def _front_matter(card: str) -> dict[str, object]:
    """The front matter's keys: ``key: value`` scalars and ``key:`` followed by ``- item`` lists."""
    assert card.startswith("---\n")
    block = card[4 : card.index("\n---\n")]
    out: dict[str, object] = {}
    key = ""
    for line in block.splitlines():
        if line.startswith("- "):
            items = out.setdefault(key, [])
            assert isinstance(items, list)
            items.append(json.loads(line[2:]))
        else:
            key, _, value = line.partition(":")
            if value.strip():
                out[key] = json.loads(value) if value.strip().startswith('"') else value.strip()
    return out


def test_readme_front_matter_has_licence_tasks_size_and_tags(rosbag_bundle: Path) -> None:
    card = (rosbag_bundle / "README.md").read_text()
    meta = _front_matter(card)
    assert meta["license"] == "cc-by-4.0" and meta["pretty_name"] == "MIRACLE navigation episodes (DeFINE VR)"
    assert meta["task_categories"] == ["robotics", "reinforcement-learning"]
    assert meta["size_categories"] == ["n<1K"] and "navigation" in meta["tags"]  # type: ignore[operator]
    assert "---" not in (rosbag_bundle / "index.html").read_text()  # the web page shows the card only


def test_size_category_and_licence_ids() -> None:
    assert [size_category(n) for n in (0, 999, 1000, 99_999, 2_000_000)] == [
        "n<1K",
        "n<1K",
        "1K<n<10K",
        "10K<n<100K",
        "n>1M",
    ]
    assert "license: odbl\n" in front_matter(title='a "quoted" title', licence="ODbL-1.0", episodes=5)
    assert 'pretty_name: "a \\"quoted\\" title"\n' in front_matter(
        title='a "quoted" title', licence="CC0-1.0", episodes=5
    )


def test_croissant_lists_every_episode_file_and_describes_the_fields(rosbag_bundle: Path) -> None:
    record = json.loads((rosbag_bundle / "croissant.json").read_text())
    manifest = json.loads((rosbag_bundle / "manifest.json").read_text())
    info = json.loads((rosbag_bundle / "info.json").read_text())
    assert record["@type"] == "sc:Dataset" and record["conformsTo"] == CONFORMS_TO
    assert record["@context"]["cr"] == "http://mlcommons.org/croissant/"
    assert record["license"].startswith("https://creativecommons.org/licenses/by/4.0")
    objects = {d["contentUrl"]: d for d in record["distribution"] if d["@type"] == "cr:FileObject"}
    episodes = {e["path"]: e for e in manifest["episodes"]}
    assert {p for p in objects if p.startswith("episodes/")} == set(episodes)
    for path, entry in episodes.items():
        assert (
            objects[path]["sha256"] == entry["sha256"] and objects[path]["encodingFormat"] == MCAP_MEDIA_TYPE
        )
        assert objects[path]["contentSize"] == f"{(rosbag_bundle / path).stat().st_size} B"
    sets = {r["@id"]: r for r in record["recordSet"]}
    frame_fields = {f["name"] for f in sets["frames"]["field"]}
    assert frame_fields == set(info["features"])
    assert {"participant", "trial", "tier", "rows"} <= {f["name"] for f in sets["episodes"]["field"]}
    for field in sets["frames"]["field"] + sets["episodes"]["field"]:
        assert re.fullmatch(r"sc:(Float|Integer|Boolean|Text)", field["dataType"]), field
        assert field["@id"].startswith(("frames/", "episodes/"))
        source = field["source"]
        target = source.get("fileSet", source.get("fileObject"))["@id"]
        assert target in {d["@id"] for d in record["distribution"]}
