"""Geometry tables of a hex world for the environments' sensors (IRL-TP §3.1, Eq. 1).

Built once per world at ``reset``: a flat occupancy list for Hex(p) tests (`CellLocator`), a
planar raster of cell ids for the ray sensors, floor/ceiling heights for the vertical rays and
per-cell lists of nearby obstacle prisms for the clearance (`WorldTables`). Queries take and
return pure-Python floats: on 3-vectors they are ~10× cheaper than numpy.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from irltp_lite.geo.hexgrid import MOVE_NAMES, SQRT3, HexLayout
from irltp_lite.geo.world import HexWorld

N_PLANAR_RAYS = 12
# Planar rays: towards the 6 neighbour centres (MOVE_NAMES order, azimuths 30°, -30°, -90°, 210°,
# 150°, 90° for flat-top hexes), then towards the 6 hexagon corners (0°, 60°, …, 300°).
PLANAR_RAY_AZIMUTHS_DEG = (30.0, -30.0, -90.0, 210.0, 150.0, 90.0) + tuple(
    60.0 * k for k in range(6)
)
RAY_NAMES = (
    tuple(f"ray_{m}" for m in MOVE_NAMES[:6])
    + tuple(f"ray_corner_{int(a)}" for a in PLANAR_RAY_AZIMUTHS_DEG[6:])
    + ("ray_up", "ray_down")
)


@lru_cache(maxsize=8)
def _planar_raster(layout: HexLayout, cols: int, rows: int, pad: float):
    """Raster of planar cell ids over the grid's bounding box grown by ``pad`` metres.

    Returns ``(x0, y0, res, ny, ids)``: raster square ``(i, j)`` covers
    ``[x0 + i res, x0 + (i+1) res) × [y0 + j res, …)`` and ``ids[i * ny + j]`` is the planar id
    ``col * rows + row`` of the cell holding its centre, or ``cols * rows`` outside the grid.
    """
    res = layout.size / 20.0
    world = HexWorld.empty((cols, rows, 1), layout)
    low, high = world.bounds
    x0, y0 = low[0] - pad, low[1] - pad
    nx = int(math.ceil((high[0] - low[0] + 2 * pad) / res))
    ny = int(math.ceil((high[1] - low[1] + 2 * pad) / res))
    gx, gy = np.meshgrid(
        x0 + res * (np.arange(nx) + 0.5), y0 + res * (np.arange(ny) + 0.5), indexing="ij"
    )
    pts = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], axis=1)
    cells = layout.point_to_cell(pts)
    inside = (cells[:, 0] >= 0) & (cells[:, 0] < cols) & (cells[:, 1] >= 0) & (cells[:, 1] < rows)
    ids = np.where(inside, cells[:, 0] * rows + cells[:, 1], cols * rows).astype(np.intp)
    ids.flags.writeable = False
    return float(x0), float(y0), res, ny, ids


def hexagon_prism_distance(dx: float, dy: float, dz: float, size: float, half_h: float) -> float:
    """Distance (m) from offset ``(dx, dy, dz)`` to a flat-top hexagonal prism at the origin.

    Fold the offset by symmetry into the 30° wedge between the corner at 60° and the top edge's
    midpoint at 90°; there the nearest boundary point is on the top edge ``y = a`` (``a`` the
    apothem) clamped to ``x <= size / 2``. The prism distance is ``sqrt(d_xy² + d_z²)``.
    """
    x, y = abs(dx), abs(dy)
    k = 0.5 * SQRT3 * x - 0.5 * y  # > 0 below the 60° line: reflect across it
    if k > 0.0:
        x, y = abs(x - SQRT3 * k), y + k
    d_y = y - 0.5 * SQRT3 * size
    d_xy = math.hypot(max(x - 0.5 * size, 0.0), d_y) if d_y > 0.0 else 0.0
    d_z = abs(dz) - half_h
    return math.hypot(d_xy, d_z) if d_z > 0.0 else d_xy


class CellLocator:
    """Hex(p) (Eq. 1) and the free-cell test for one point, in pure Python (cheap per step).

    Args:
        world: the `HexWorld`.
    """

    def __init__(self, world: HexWorld):
        lay = world.layout
        self.world = world
        self.cols, self.rows, self.levels = world.shape
        self.size, self.h_step = lay.size, lay.h_step
        self.axial = lay.offset == "axial"
        # flat C order: (col * rows + row) * levels + level
        self.blocked = world.occupancy.reshape(-1).tolist()

    def locate(self, x: float, y: float, z: float) -> tuple[int, int, int, int]:
        """Hex(p) of Eq. 1 in pure Python, rounding exactly like `HexLayout.point_to_cell`.

        Returns ``(col, row, level, index)`` with ``index = -1`` outside the grid or in an
        obstacle, else the flat cell index.
        """
        xs, ys = x / self.size, y / self.size
        q = (2.0 / 3.0) * xs
        r = -xs / 3.0 + ys / SQRT3
        s = -q - r
        rq, rr, rs = math.floor(q + 0.5), math.floor(r + 0.5), math.floor(s + 0.5)
        dq, dr, ds = abs(rq - q), abs(rr - r), abs(rs - s)
        if dq >= dr and dq >= ds:  # cube_round: fix the component with the largest error
            rq = -rr - rs
        elif dr >= ds:
            rr = -rq - rs
        col = int(rq)
        row = int(rr) if self.axial else int(rr) + (col - (col & 1)) // 2
        level = math.floor(z / self.h_step + 0.5)
        if 0 <= col < self.cols and 0 <= row < self.rows and 0 <= level < self.levels:
            index = (col * self.rows + row) * self.levels + level
            return col, row, level, (-1 if self.blocked[index] else index)
        return col, row, level, -1


class WorldTables(CellLocator):
    """Per-world lookup tables that make ``step`` cheap (built once per world).

    Args:
        world: the `HexWorld`.
        ray_range: range of the ray sensors (m).
        ray_step: spacing of the marched ray samples (m).
    """

    def __init__(self, world: HexWorld, ray_range: float, ray_step: float):
        super().__init__(world)
        lay = world.layout
        occ = world.occupancy
        self.ray_range = float(ray_range)
        x0, y0, res, ny, ids = _planar_raster(
            lay, self.cols, self.rows, ray_range + 2 * lay.size / 20.0
        )
        self.x0, self.y0, self.inv_res, self.ny = x0, y0, 1.0 / res, ny
        occ2 = np.concatenate([occ.reshape(-1, self.levels), np.ones((1, self.levels), bool)])
        self.planar_blocked = np.take(np.ascontiguousarray(occ2.T), ids, axis=1)  # (levels, raster)
        # Ray offsets in raster units: sample k of ray j at t_k = (k + 1) * ray_step, then a
        # sentinel sample clipped onto the raster's last square (outside the grid, so blocked)
        # whose distance is the range: argmax then finds the first blocked sample of every ray.
        n_samples = max(1, math.ceil(ray_range / ray_step))
        t = np.minimum(ray_step * np.arange(1, n_samples + 1), ray_range)
        az = np.deg2rad(PLANAR_RAY_AZIMUTHS_DEG)
        di = np.rint(np.cos(az)[:, None] * t[None, :] / res).astype(np.intp)
        dj = np.rint(np.sin(az)[:, None] * t[None, :] / res).astype(np.intp)
        sentinel = np.full((len(az), 1), 2 * ids.size, dtype=np.intp)
        self.ray_offsets = np.concatenate([di * ny + dj, sentinel], axis=1)  # (12, n_samples + 1)
        self.ray_t = np.append(t, ray_range)
        self.ray_t_unit = (self.ray_t / ray_range).astype(np.float32)
        self._idx = np.empty_like(self.ray_offsets)
        self._hit = np.empty(self.ray_offsets.shape, dtype=bool)
        self._first = np.empty(len(az), dtype=np.intp)
        assert ids[-1] == self.cols * self.rows, (
            "the raster's last square must lie outside the grid"
        )
        # Vertical rays: z of the first blocked (or outside) slab face above / below each cell.
        self.ceiling, self.floor = self._slab_faces(occ)
        self.nearby_obstacles = self._nearby_obstacles()  # list over cells of centre tuples

    def _slab_faces(self, occ: np.ndarray) -> tuple[list[float], list[float]]:
        cols, rows, levels = occ.shape
        above = np.full((cols, rows, levels), levels, dtype=np.int64)
        below = np.full((cols, rows, levels), -1, dtype=np.int64)
        for k in range(levels - 2, -1, -1):  # loop over levels only (a handful)
            above[:, :, k] = np.where(occ[:, :, k + 1], k + 1, above[:, :, k + 1])
        for k in range(1, levels):
            below[:, :, k] = np.where(occ[:, :, k - 1], k - 1, below[:, :, k - 1])
        ceiling = (above - 0.5) * self.h_step
        floor = (below + 0.5) * self.h_step
        return ceiling.reshape(-1).tolist(), floor.reshape(-1).tolist()

    def first_collision(
        self, p0: tuple, p1: tuple, max_step: float
    ) -> tuple[float | None, int, tuple]:
        """As `irltp_lite.geo.uav.first_collision`: sample ``t = k/n`` (``p0`` assumed free).

        Returns ``(t, n, cell)``: the first colliding fraction (``None`` if none), the number of
        sub-segments ``n`` and `locate` of ``p1`` (only meaningful when ``t`` is ``None``).
        """
        dx, dy, dz = p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]
        n = max(1, math.ceil(math.sqrt(dx * dx + dy * dy + dz * dz) / max_step))
        step = 1.0 / n
        for k in range(1, n):
            t = k * step
            if self.locate(p0[0] + t * dx, p0[1] + t * dy, p0[2] + t * dz)[3] < 0:
                return t, n, ()
        end = self.locate(*p1)
        return (1.0 if end[3] < 0 else None), n, end

    def planar_rays(
        self, x: float, y: float, level: int, out: np.ndarray | None = None
    ) -> np.ndarray:
        """Distances ``(12,)`` (m) along the planar rays, quantised to the ray step (~0.1·size).

        With ``out`` (a float32 ``(12,)`` view), write ``distance / ray_range`` there instead,
        through preallocated buffers (no allocation: this runs every step).
        """
        base = int((x - self.x0) * self.inv_res) * self.ny + int((y - self.y0) * self.inv_res)
        if out is None:
            hit = self.planar_blocked[level].take(self.ray_offsets + base, mode="clip")
            return self.ray_t.take(hit.argmax(axis=1))
        np.add(self.ray_offsets, base, out=self._idx)
        self.planar_blocked[level].take(self._idx, mode="clip", out=self._hit)
        self._hit.argmax(axis=1, out=self._first)
        return self.ray_t_unit.take(self._first, mode="clip", out=out)

    def vertical_rays(self, index: int, z: float) -> tuple[float, float]:
        """Exact distances up and down to the next blocked slab face (capped at the range)."""
        return min(self.ceiling[index] - z, self.ray_range), min(
            z - self.floor[index], self.ray_range
        )

    def _nearby_obstacles(self) -> list[tuple]:
        """Per cell, the centres of the obstacle prisms that can lie within ``size`` of a point
        in it: its column and the 6 planar neighbours, levels within ``ceil(size / h_step)``
        (a ring-2 hexagon is at least ``size`` away). Vectorised over cells."""
        world = self.world
        cells = world.all_cells()
        planar = np.concatenate([cells[:, None], world.layout.neighbors(cells)[:, :6]], axis=1)
        m = math.ceil(self.size / self.h_step)
        dl = np.zeros((2 * m + 1, 1, 3), dtype=np.int64)
        dl[:, 0, 2] = np.arange(-m, m + 1)
        cand = (planar[:, None] + dl[None]).reshape(len(cells), -1, 3)  # (n, 7 (2m+1), 3)
        blocked = ~world.is_free(cand) & world.in_bounds(cand)
        centres = world.layout.cell_to_point(cand.reshape(-1, 3)).reshape(cand.shape)
        counts = blocked.sum(axis=1).tolist()
        flat = list(map(tuple, centres[blocked].tolist()))
        starts = np.concatenate([[0], np.cumsum(counts)]).tolist()
        return [tuple(flat[starts[i] : starts[i + 1]]) for i in range(len(cells))]

    def clearance(self, x: float, y: float, z: float, index: int) -> float:
        """Distance (m) from a point in free cell ``index`` to the nearest obstacle prism,
        capped at ``size`` (obstacles farther away are not searched)."""
        best = self.size
        half = 0.5 * self.h_step
        for cx, cy, cz in self.nearby_obstacles[index]:  # at most 20, usually a few
            d = hexagon_prism_distance(x - cx, y - cy, z - cz, self.size, half)
            if d < best:
                best = d
        return best
