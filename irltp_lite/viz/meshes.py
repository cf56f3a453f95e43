"""Triangle meshes (numpy only) for meshcat scenes: hexagonal prisms (obstacles, free cells) and tubes.

The prisms of the IRL-TP paper's figures (Fig. 1–2, 6–7): one mesh per colour, every cell's
prism stacked at its altitude level.
"""

from __future__ import annotations

import numpy as np

from irltp_lite.geo.hexgrid import HexLayout


def hex_prism_mesh(
    layout: HexLayout, cells: np.ndarray, *, shrink: float = 1.0, top_only: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """One merged triangle mesh of the hex prisms of ``cells`` (level k spans ``(k ± ½) h_step``).

    Every triangle has its own three vertices, so the viewer's vertex normals are face normals
    (flat shading). Triangles wind counter-clockwise seen from outside.

    Args:
        layout: the hex geometry.
        cells: ``(N, 3)`` cells.
        shrink: scale of each hexagon about its centre (< 1 leaves gaps between prisms).
        top_only: only the top face of each prism (a flat tile), e.g. for a floor.

    Returns:
        ``(vertices (3 * T, 3) float32, faces (T, 3) uint32)`` with ``T = 20 N`` (``4 N`` if
        ``top_only``).
    """
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
    centres = layout.cell_to_point(cells)
    ring = centres[:, None, :2] + shrink * (layout.corners(cells) - centres[:, None, :2])
    z0 = (centres[:, 2] - 0.5 * layout.h_step)[:, None, None] + np.zeros((1, 6, 1))
    bottom = np.concatenate([ring, z0], axis=2)  # (N, 6, 3)
    top = bottom + np.array([0.0, 0.0, layout.h_step])
    corners = np.concatenate([bottom, top], axis=1)  # (N, 12, 3): bottom 0-5, top 6-11
    j = np.arange(1, 5)
    tris = [np.stack([np.full(4, 6), 6 + j, 7 + j], axis=1)]  # top fan, normal +z
    if not top_only:
        a, b = np.arange(6), (np.arange(6) + 1) % 6
        tris += [
            np.stack([np.zeros(4, int), j + 1, j], axis=1),  # bottom fan, normal -z
            np.stack([a, b, 6 + b], axis=1),  # sides, outward
            np.stack([a, 6 + b, 6 + a], axis=1),
        ]
    local = np.concatenate(tris)  # (20, 3) or (4, 3) indices into one prism's 12 corners
    vertices = corners[:, local.ravel(), :].reshape(-1, 3).astype(np.float32)
    faces = np.arange(len(vertices), dtype=np.uint32).reshape(-1, 3)
    return vertices, faces


def tube_mesh(points: np.ndarray, radius: float, sides: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """A merged triangle mesh of open tubes (``sides``-gon cross-section) along a polyline.

    WebGL ignores line widths above 1 px, so trajectories are also drawn as tubes to stay visible.

    Args:
        points: ``(T, 3)`` polyline vertices in metres.
        radius: tube radius (m); sides: polygon sides of the cross-section.

    Returns:
        ``(vertices (6 * sides * S, 3) float32, faces (2 * sides * S, 3) uint32)`` for the
        ``S`` segments of non-zero length.
    """
    a, b = points[:-1], points[1:]
    axis = b - a
    length = np.linalg.norm(axis, axis=1)
    keep = length > 1e-9
    a, b, axis = a[keep], b[keep], axis[keep] / length[keep, None]
    # any unit vector not parallel to the axis, then an orthonormal frame (u, v) around it
    helper = np.where(np.abs(axis[:, 2:3]) < 0.9, [[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(axis, u)
    angle = 2 * np.pi * np.arange(sides) / sides
    ring = radius * (
        np.cos(angle)[None, :, None] * u[:, None] + np.sin(angle)[None, :, None] * v[:, None]
    )
    lo, hi = a[:, None] + ring, b[:, None] + ring  # (S, sides, 3)
    k, k1 = np.arange(sides), (np.arange(sides) + 1) % sides
    quads = np.stack([lo[:, k], lo[:, k1], hi[:, k1], lo[:, k], hi[:, k1], hi[:, k]], axis=2)
    vertices = quads.reshape(-1, 3).astype(np.float32)  # (S, sides, 6, 3): two triangles a side
    return vertices, np.arange(len(vertices), dtype=np.uint32).reshape(-1, 3)
