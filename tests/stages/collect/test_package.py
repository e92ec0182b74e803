"""Everything the page and the settings need ships in the package (pyproject's package-data globs)."""

from __future__ import annotations

import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
COLLECT = REPO / "stages" / "collect"


def test_every_asset_file_is_package_data() -> None:
    config = tomllib.loads((REPO / "pyproject.toml").read_text())
    globs = config["tool"]["setuptools"]["package-data"]["stages.collect"]
    assets = [p for sub in ("static", "define_assets") for p in (COLLECT / sub).rglob("*") if p.is_file()]
    assets = [p for p in assets if "__pycache__" not in p.parts]
    assert len(assets) > 20
    missing = [
        str(p.relative_to(COLLECT)) for p in assets if not any(p.relative_to(COLLECT).match(g) for g in globs)
    ]
    assert missing == []


def test_three_js_is_vendored_with_its_licence_and_nothing_is_fetched() -> None:
    vendor = COLLECT / "static" / "vendor"
    assert "MIT License" in (vendor / "three.LICENSE").read_text()
    assert "REVISION = '187'" in (vendor / "three.core.js").read_text()
    for page in (COLLECT / "static").glob("*.*"):
        text = page.read_text()
        assert "http://" not in text and "https://" not in text and "//cdn" not in text, page.name
