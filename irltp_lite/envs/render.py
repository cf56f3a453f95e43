"""``rgb_array`` rendering of the hex navigation environments with matplotlib (Agg, no pyplot).

A top view: free hexes white, obstacle columns grey by the fraction of their levels blocked, the
flown trail in blue, start and goal marked. Imported only when an environment renders.
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure


def render_rgb(
    world,
    start: np.ndarray,
    goal: np.ndarray,
    trail: list[tuple[float, ...]] | np.ndarray,
    *,
    size_px: tuple[int, int] = (480, 480),
) -> np.ndarray:
    """Draw the world from above with the trail of positions.

    Args:
        world: a `irltp_lite.geo.world.HexWorld`.
        start, goal: cells ``(3,)``.
        trail: positions ``(T, 2)`` or ``(T, 3)`` in metres (only x, y drawn).
        size_px: image ``(width, height)`` in pixels.

    Returns:
        ``(height, width, 3)`` uint8 image.
    """
    cols, rows, levels = world.shape
    planar = np.stack(
        np.meshgrid(np.arange(cols), np.arange(rows), [0], indexing="ij"), -1
    ).reshape(-1, 3)
    blocked = world.occupancy.reshape(cols * rows, levels).mean(axis=1)
    shade = 1.0 - 0.75 * blocked  # white free, darker grey the more levels are blocked
    fig = Figure(figsize=(size_px[0] / 100, size_px[1] / 100), dpi=100)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0.02, 0.02, 0.96, 0.96))
    polys = PolyCollection(
        world.layout.corners(planar), facecolors=np.repeat(shade[:, None], 3, 1), edgecolors="0.6"
    )
    ax.add_collection(polys)
    ends = world.layout.cell_to_point(np.stack([start, goal]))
    ax.plot(*ends[0, :2], "o", color="tab:green", ms=8)
    ax.plot(*ends[1, :2], "*", color="tab:red", ms=14)
    path = np.asarray(trail, dtype=float).reshape(len(trail), -1)
    if len(path):
        ax.plot(path[:, 0], path[:, 1], "-", color="tab:blue", lw=2)
        ax.plot(path[-1, 0], path[-1, 1], "o", color="tab:blue", ms=6)
    low, high = world.bounds
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_aspect("equal")
    ax.set_axis_off()
    canvas.draw()
    image = np.asarray(canvas.buffer_rgba())[..., :3].copy()
    fig.clear()
    return image
