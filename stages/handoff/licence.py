"""The bundle's ``LICENSE.md``: which licence the data is under, and the code notice.

The data licence is the study's choice (``--licence``, an SPDX id); the file names it and links its full
legal text rather than copying it. The code notice covers the MIRACLE code that wrote the bundle (MIT),
which is not part of the data.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["LICENCES", "Licence", "licence_text"]


@dataclass(frozen=True)
class Licence:
    """One data licence: SPDX id, full name, link to the legal text, whether it asks for attribution."""

    spdx: str
    name: str
    url: str
    attribution: bool


LICENCES: dict[str, Licence] = {
    lic.spdx: lic
    for lic in (
        Licence(
            "CC-BY-4.0",
            "Creative Commons Attribution 4.0 International",
            "https://creativecommons.org/licenses/by/4.0/legalcode",
            True,
        ),
        Licence(
            "CC-BY-SA-4.0",
            "Creative Commons Attribution-ShareAlike 4.0 International",
            "https://creativecommons.org/licenses/by-sa/4.0/legalcode",
            True,
        ),
        Licence(
            "CC-BY-NC-4.0",
            "Creative Commons Attribution-NonCommercial 4.0 International",
            "https://creativecommons.org/licenses/by-nc/4.0/legalcode",
            True,
        ),
        Licence(
            "CC0-1.0",
            "Creative Commons CC0 1.0 Universal (public domain dedication)",
            "https://creativecommons.org/publicdomain/zero/1.0/legalcode",
            False,
        ),
        Licence(
            "ODbL-1.0",
            "Open Data Commons Open Database License v1.0",
            "https://opendatacommons.org/licenses/odbl/1-0/",
            True,
        ),
    )
}

CODE_LICENCE = "MIT"


def licence_text(spdx: str, title: str, maintainer: str) -> str:
    """The Markdown of ``LICENSE.md`` for data licence ``spdx`` (a key of :data:`LICENCES`)."""
    lic = LICENCES[spdx]
    credit = (
        f"When you use or share it, credit **{maintainer}** as the source of *{title}*, link this licence, "
        "and say whether you changed the data."
        if lic.attribution
        else "No attribution is required, though citing the source is appreciated."
    )
    return (
        "# Licence\n\n"
        "## Data\n\n"
        f"The data in this bundle (`episodes/`, `rosbag2/` when present, `manifest.json`, `reports/` and the "
        f"dataset card `README.md`) is licensed under the **{lic.name}** licence (SPDX `{lic.spdx}`).\n"
        f"The full legal text: <{lic.url}>.\n\n"
        f"{credit}\n\n"
        "The licence covers the data as released. It does not permit trying to re-identify participants: "
        "the pseudonyms are keyed and the key is not part of this bundle.\n\n"
        "## Code and schemas\n\n"
        "The JSON Schemas, ROS 2 message definitions and the Foxglove layout in this bundle are part of "
        f"the MIRACLE pipeline and are licensed under the {CODE_LICENCE} licence (SPDX `{CODE_LICENCE}`), "
        "like the code that wrote the bundle.\n"
    )
