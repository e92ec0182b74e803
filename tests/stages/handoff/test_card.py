"""The dataset card: the seven datasheet sections, in order, with numbers taken from the data."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from stages.common.io.dataset import read_episode_meta
from stages.common.io.episode_io import read_manifest
from stages.handoff.card import SECTIONS, BundleFacts, render_card
from stages.handoff.card_facts import card_facts
from stages.handoff.card_html import card_html
from stages.handoff.config import HandoffConfig
from tests.stages.handoff.tiny_dataset import make_dataset


def _card(dataset: Path, tmp_path: Path, **options: object) -> str:
    manifest = read_manifest(dataset)
    metas = [read_episode_meta(dataset / e["path"]) for e in manifest["episodes"]]
    config = HandoffConfig(dataset, tmp_path / "bundle", **options)  # type: ignore[arg-type]
    return render_card(card_facts(manifest, metas), config, BundleFacts(123_456, 0, "jazzy"))


def test_bundle_card_has_every_datasheet_section_in_order(rosbag_bundle: Path) -> None:
    card = (rosbag_bundle / "README.md").read_text()
    headings = re.findall(r"^## (.+)$", card, flags=re.MULTILINE)
    assert headings == list(SECTIONS)
    assert card.split("---\n\n", 1)[1].startswith("# MIRACLE navigation episodes")  # after the hub metadata
    for section in SECTIONS:
        body = card.split(f"## {section}\n", 1)[1].split("\n## ", 1)[0]
        assert len(body.split()) >= 25, f"section {section!r} is too thin to be useful"
    assert not re.search(r"\b(None|nan|TODO|TBD|null)\b", card)


def test_card_numbers_come_from_the_manifest_and_metadata(rosbag_bundle: Path) -> None:
    card = (rosbag_bundle / "README.md").read_text()
    manifest = read_manifest(rosbag_bundle)
    rows = sum(e["rows"] for e in manifest["episodes"])
    source = sum(e["source_rows"] for e in manifest["episodes"])
    assert "4 episodes of 2 participants (simulated)" in card
    assert f"| kept frames | {rows:,} of {source:,} logged rows |" in card
    assert "| curriculum tiers | 1 (2), 2 (2) |" in card
    assert "| blocks | test (2), training (2) |" in card
    assert "Rows dropped, by reason: non_finite (4); rows repaired: none." in card
    assert "1 raw file could not be used: empty movement file (1)" in card
    assert "(`p-` and 12 hex digits)" in card and "2-anonymity" in card
    assert "4 rosbag2 bags" in card and "ROS 2 Jazzy" in card
    assert "| participants | 2 (2 episodes each) |" in card
    assert "matched by distance (2), the only goal (2)" in card
    assert "Ages became 10-year bands." in card
    assert "**Curriculum tiers.** Trial index." in card
    assert "Creative Commons Attribution 4.0 International (`CC-BY-4.0`)" in card


def test_card_follows_the_configuration(tiny_dataset: Path, tmp_path: Path) -> None:
    card = _card(
        tiny_dataset,
        tmp_path,
        origin="recorded",
        licence="CC0-1.0",
        maintainer="the Example Lab",
        contact="data@example.org",
        ethics="Approved by the example ethics board, protocol 12",
        funding="The Example Foundation, grant 7",
    )
    assert "(recorded)" in card and "(simulated)" not in card
    assert "Yes: each participant is a keyed pseudonym." in card
    assert "Maintained by the Example Lab. Contact: data@example.org." in card
    assert "**Ethical review.** Approved by the example ethics board, protocol 12" in card
    assert "`CC0-1.0`" in card
    assert "**Funding.** The Example Foundation, grant 7" in card
    assert "rosbag2" not in card.split("## Distribution", 1)[1].split("**Licence.**")[0]


def test_card_without_tiers_says_so(tmp_path: Path) -> None:
    dataset = make_dataset(tmp_path / "untiered")
    card = _card(dataset, tmp_path)
    assert "| curriculum tiers | none assigned yet |" in card
    assert "Curriculum tiers." not in card


@pytest.mark.parametrize("origin", ["auto", "simulated"])
def test_simulated_card_warns_it_is_not_evidence_about_people(
    tiny_dataset: Path, tmp_path: Path, origin: str
) -> None:
    card = _card(tiny_dataset, tmp_path, origin=origin)
    assert "it is not evidence about how people navigate" in card
    assert "Not applicable: no people took part." in card


def test_withheld_quasi_identifiers_read_as_withheld(tiny_dataset: Path, tmp_path: Path) -> None:
    manifest = read_manifest(tiny_dataset)
    manifest["anonymisation"] = {
        **manifest["anonymisation"],
        "age_band_years_used": None,
        "suppressed_participants": 2,
    }
    metas = [read_episode_meta(tiny_dataset / e["path"]) for e in manifest["episodes"]]
    for meta in metas:
        meta["quasi_identifiers"] = {"age_band": None, "gender": None, "degree": None}
    config = HandoffConfig(tiny_dataset, tmp_path / "bundle")
    card = render_card(card_facts(manifest, metas), config, BundleFacts(1, 0, "jazzy"))
    assert "Ages were withheld for every participant: no age band kept groups of at least k=2." in card
    assert "2 participants had them withheld" in card
    assert "by age band: withheld (2); by gender: withheld (2); by degree: withheld (2)" in card


def test_card_shows_the_paths_figure(rosbag_bundle: Path) -> None:
    card = (rosbag_bundle / "README.md").read_text()
    assert "![Every participant path, training and test block](figures/paths.png)" in card
    png = (rosbag_bundle / "figures" / "paths.png").read_bytes()
    assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 10_000


def test_tier_summary_becomes_a_table(tiny_dataset: Path, tmp_path: Path) -> None:
    manifest = read_manifest(tiny_dataset)
    manifest["tiers"] = {
        "method": "trial_index",
        "description": "tiers by trial number; tier 1 = the latest trials",
        "summary": [{"episodes": 2, "mean_score": 80.0, "tier": 1, "trials": [2, 2], "blocks": {"test": 2}}],
    }
    manifest["reports"] = [{"path": "reports/tiers.png", "sha256": "0" * 64}]
    metas = [read_episode_meta(tiny_dataset / e["path"]) for e in manifest["episodes"]]
    config = HandoffConfig(tiny_dataset, tmp_path / "bundle")
    card = render_card(card_facts(manifest, metas), config, BundleFacts(1, 0, "jazzy"))
    assert (
        "**Curriculum tiers.** Tiers by trial number; tier 1 = the latest trials (method `trial_index`)."
        in card
    )
    table = "| tier | episodes | mean score | trials | blocks |\n| --- | --- | --- | --- | --- |\n"
    assert table + "| 1 | 2 | 80.00 | 2-2 | test 2 |" in card
    assert "![Curriculum tiers](reports/tiers.png)" in card


def test_card_web_page_mirrors_the_card(rosbag_bundle: Path) -> None:
    page = (rosbag_bundle / "index.html").read_text()
    assert re.findall(r"<h2>(.+?)</h2>", page) == list(SECTIONS)
    assert '<img alt="Every participant path, training and test block" src="figures/paths.png">' in page
    assert "<td>episodes</td><td>4</td>" in page and "<strong>Licence.</strong>" in page


def test_card_web_page_escapes_text() -> None:
    page = card_html("# A <script>alert(1)</script> title\n\n**x** `<b>`", "t")
    assert "<script>" not in page and "&lt;script&gt;" in page and "<code>&lt;b&gt;</code>" in page
