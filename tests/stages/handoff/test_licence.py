"""LICENSE.md names the data licence chosen for the study and the code licence."""

from __future__ import annotations

from pathlib import Path

import pytest

from stages.handoff.licence import LICENCES, licence_text


def test_default_bundle_licence_is_cc_by(rosbag_bundle: Path) -> None:
    text = (rosbag_bundle / "LICENSE.md").read_text()
    assert "**Creative Commons Attribution 4.0 International** licence (SPDX `CC-BY-4.0`)" in text
    assert "https://creativecommons.org/licenses/by/4.0/legalcode" in text
    assert "MIT licence" in text and "credit **the MIRACLE study team**" in text


@pytest.mark.parametrize("spdx", sorted(LICENCES))
def test_every_licence_names_itself_and_links_its_text(spdx: str) -> None:
    text = licence_text(spdx, "A title", "A lab")
    lic = LICENCES[spdx]
    assert f"SPDX `{spdx}`" in text and lic.url in text and lic.name in text
    assert ("credit **A lab**" in text) == lic.attribution
