"""A ``nav_msgs/OccupancyGrid`` as the navigator's room: its extent and boxes for its occupied cells.

The navigator's room frame is centred (docs/FORMAT.md), so the grid must be centred on the ``odom`` origin
(within one cell). Every row's runs of occupied cells (value >= ``occupied``, 50 as ``map_server``'s
threshold) become boxes ``(cx, cy, half_x, half_y)``; unknown cells (-1) count as free. Rotated grids are
refused.
"""

from __future__ import annotations

import math

from stages.common.ros2 import msgs as m
from stages.validate_go1.errors import ScenarioError

__all__ = ["room_from_grid"]

Box = tuple[float, float, float, float]


def room_from_grid(grid: m.OccupancyGrid, occupied: int = 50) -> tuple[tuple[float, float], tuple[Box, ...]]:
    """``(room_size, obstacles)`` from a map (module doc)."""
    info = grid.info
    res, w, h = float(info.resolution), int(info.width), int(info.height)
    q = info.origin.orientation
    if res <= 0 or w < 2 or h < 2 or len(grid.data) != w * h:
        raise ScenarioError(f"/map: {w} x {h} cells of {res} m with {len(grid.data)} values is not a map")
    if abs(q.z) > 1e-6 or abs(q.x) > 1e-6 or abs(q.y) > 1e-6:
        raise ScenarioError("/map: a rotated map is not supported; publish it axis-aligned with odom")
    size = (w * res, h * res)
    ox, oy = float(info.origin.position.x), float(info.origin.position.y)
    if math.hypot(ox + size[0] / 2, oy + size[1] / 2) > res:
        raise ScenarioError(
            f"/map: its centre ({ox + size[0] / 2:.2f}, {oy + size[1] / 2:.2f}) is not the odom origin; the "
            "room frame is centred (docs/FORMAT.md)"
        )
    boxes: list[Box] = []
    for row in range(h):
        cells = grid.data[row * w : (row + 1) * w]
        col = 0
        while col < w:
            if cells[col] < occupied:
                col += 1
                continue
            end = col
            while end < w and cells[end] >= occupied:
                end += 1
            boxes.append((ox + (col + end) * res / 2, oy + (row + 0.5) * res, (end - col) * res / 2, res / 2))
            col = end
    return size, tuple(boxes)
