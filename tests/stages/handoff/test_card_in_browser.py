"""``index.html`` rendered by a real headless Chromium (Debian's, installed by ``make setup``): both
figures load and the table header says what its columns are."""

from __future__ import annotations

import asyncio
import json
import shutil
from pathlib import Path
from typing import Any

from stages.common.browser import chromium_path, launch

_PROBE = """JSON.stringify({
  images: Array.from(document.images).map(i => ({src: i.getAttribute('src'), complete: i.complete,
                                                   width: i.naturalWidth, height: i.naturalHeight})),
  headers: Array.from(document.querySelectorAll('thead th')).map(th => th.textContent.trim()),
  headings: Array.from(document.querySelectorAll('h2')).map(h => h.textContent),
})"""
_LOADED = "Array.from(document.images).every(i => i.complete) && document.readyState === 'complete'"


async def _render(url: str) -> tuple[dict[str, Any], bytes]:
    async with launch() as browser:
        page = await browser.new_page(url, width=1000, height=800)
        await page.wait_for(_LOADED)
        return json.loads(await page.evaluate(_PROBE)), await page.screenshot()


def _open(bundle: Path) -> tuple[dict[str, Any], bytes]:
    assert chromium_path() is not None, "Debian's chromium is missing: run `make setup` (it installs it)"
    return asyncio.run(_render((bundle / "index.html").resolve().as_uri()))


def test_both_figures_load_and_the_table_header_is_filled(tiered_bundle: Path, tmp_path: Path) -> None:
    page, png = _open(Path(shutil.copytree(tiered_bundle, tmp_path / "copy")))
    sources = sorted(image["src"] for image in page["images"])
    assert sources == ["figures/paths.png", "reports/tiers.png"]
    for image in page["images"]:
        assert image["complete"] and image["width"] > 100 and image["height"] > 100, image
    assert page["headers"][:2] == ["property", "value"] and all(page["headers"])
    assert "Composition" in page["headings"] and png[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_missing_figure_is_seen_as_missing(tiered_bundle: Path, tmp_path: Path) -> None:
    copy = Path(shutil.copytree(tiered_bundle, tmp_path / "copy"))
    (copy / "reports" / "tiers.png").unlink()
    page, _ = _open(copy)
    broken = [i["src"] for i in page["images"] if i["width"] == 0]
    assert broken == ["reports/tiers.png"]
