"""``tiers.png``: every title and axis label lies inside the figure (issue 20: the x-axis label was cut
off by ``tight_layout`` with equal-aspect panels)."""

from __future__ import annotations

import io

import matplotlib.image as mpimg
import numpy as np
import pytest

from stages.tiers.summary import paths_figure, paths_png


def _info(levels: int) -> tuple[list[int], list[dict[str, object]]]:
    rng = np.random.default_rng(0)
    tiers, info = [], []
    for tier in range(1, levels + 1):
        for _ in range(3):
            xy = np.cumsum(rng.normal(0, 0.2, (40, 2)), axis=0)
            tiers.append(tier)
            info.append({"xy": xy.tolist(), "goal": [1.0, 2.0], "room_size": [10.0, 4.0, 10.0]})
    return tiers, info


@pytest.mark.parametrize("levels", [1, 3, 5])
def test_every_label_and_title_is_inside_the_figure(levels: int) -> None:
    fig = paths_figure(*_info(levels))
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    texts = [fig._suptitle] + [t for ax in fig.axes for t in (ax.xaxis.label, ax.yaxis.label, ax.title)]
    inside = fig.bbox.padded(0.5)  # half a pixel of rounding
    for text in texts:
        if text is None or not text.get_text():
            continue
        box = text.get_window_extent(renderer)
        assert inside.contains(box.x0, box.y0) and inside.contains(box.x1, box.y1), (
            f"{text.get_text()!r} at {box.bounds} leaves the figure {fig.bbox.bounds}"
        )
    assert sum(1 for ax in fig.axes if ax.xaxis.label.get_text() == "x (m)") == levels


def test_the_png_is_the_figure_and_the_same_bytes_every_time() -> None:
    tiers, info = _info(2)
    png = paths_png(tiers, info)
    assert png == paths_png(tiers, info)
    image = mpimg.imread(io.BytesIO(png), format="png")
    assert image.shape[1] > image.shape[0] > 300
