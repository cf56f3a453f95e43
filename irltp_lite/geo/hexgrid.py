"""Flat-top hexagonal grids stacked in altitude levels: the state map s_t = Hex(p_t) of Eq. 1.

Vocabulary and formulas follow the Red Blob Games hexagon guide (cube coordinates
``(q, r, s)`` with ``q + r + s = 0``). Cells are stored as ``(col, row, level)`` in one of two
offset conventions:

* ``"odd-q"``: odd columns are shoved down by half a hex (the published dataset's geometry);
* ``"axial"``: ``(col, row)`` are the axial ``(q, r)`` themselves (a rhombus-shaped map).

Every function accepts a single ``(3,)`` vector or an ``(N, 3)`` array and is vectorised.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from irltp_lite.errors import InvalidInputError

SQRT3 = float(np.sqrt(3.0))

# Cube directions, index = direction number (Red Blob order). Direction 0 is +q ("east").
CUBE_DIRECTIONS = np.array(
    [[1, 0, -1], [1, -1, 0], [0, -1, 1], [-1, 0, 1], [-1, 1, 0], [0, 1, -1]], dtype=np.int64
)
# The 8 moves of the 3D grid: six planar hex directions, then up and down one level.
MOVE_NAMES = ("+q", "+q-r", "-r", "-q", "-q+r", "+r", "up", "down")
N_MOVES = len(MOVE_NAMES)
OFFSETS = ("odd-q", "axial")


def _as_2d(array: np.ndarray | list, dtype: type, width: int = 3) -> tuple[np.ndarray, bool]:
    """Return ``(array as (N, width), was_1d)``."""
    arr = np.asarray(array, dtype=dtype)
    single = arr.ndim == 1
    arr = np.atleast_2d(arr)
    if arr.ndim != 2 or arr.shape[1] != width:
        raise InvalidInputError(f"expected shape (N, {width}) or ({width},), got {np.shape(array)}")
    return arr, single


def _restore(arr: np.ndarray, single: bool) -> np.ndarray:
    return arr[0] if single else arr


# --- cube coordinates -------------------------------------------------------------------------


def cube_round(frac: np.ndarray) -> np.ndarray:
    """Round fractional cube coordinates ``(N, 3)`` to the nearest hex, keeping ``q + r + s = 0``.

    The component with the largest rounding error is recomputed from the other two.
    """
    frac, single = _as_2d(frac, np.float64)
    rounded = np.floor(frac + 0.5)
    diff = np.abs(rounded - frac)
    worst = np.argmax(diff, axis=1)
    rows = np.arange(len(frac))
    others = rounded.sum(axis=1) - rounded[rows, worst]
    rounded[rows, worst] = -others
    return _restore(rounded.astype(np.int64), single)


def cube_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hex distance between cube coordinates (max of the absolute component differences)."""
    return np.abs(np.asarray(a) - np.asarray(b)).max(axis=-1)


def cube_neighbor(cube: np.ndarray, direction: int) -> np.ndarray:
    """The neighbour of ``cube`` in ``direction`` (0–5)."""
    return np.asarray(cube, dtype=np.int64) + CUBE_DIRECTIONS[direction % 6]


def cube_neighbors(cube: np.ndarray) -> np.ndarray:
    """All six neighbours: ``(3,) -> (6, 3)`` or ``(N, 3) -> (N, 6, 3)``."""
    return np.asarray(cube, dtype=np.int64)[..., None, :] + CUBE_DIRECTIONS


def cube_rotate(cube: np.ndarray, k: int = 1) -> np.ndarray:
    """Rotate about the origin by ``k`` × 60° counter-clockwise (``(q, r, s) -> (-r, -s, -q)``)."""
    out = np.asarray(cube, dtype=np.int64)
    for _ in range(k % 6):
        out = -out[..., [1, 2, 0]]
    return out


def cube_reflect(cube: np.ndarray, axis: str = "q") -> np.ndarray:
    """Reflect across the ``q``, ``r`` or ``s`` axis (that component kept, the other two swapped)."""
    swap = {"q": [0, 2, 1], "r": [2, 1, 0], "s": [1, 0, 2]}
    if axis not in swap:
        raise InvalidInputError(f"reflection axis must be 'q', 'r' or 's', got {axis!r}")
    return np.asarray(cube, dtype=np.int64)[..., swap[axis]]


def cube_ring(center: np.ndarray, radius: int) -> np.ndarray:
    """The ``6 * radius`` hexes at exactly ``radius`` from ``center`` (``(1, 3)`` for radius 0)."""
    center = np.asarray(center, dtype=np.int64)
    if radius < 0:
        raise InvalidInputError(f"ring radius must be >= 0, got {radius}")
    if radius == 0:
        return center[None, :].copy()
    steps = np.repeat(CUBE_DIRECTIONS, radius, axis=0)  # walk each side of the ring
    start = center + CUBE_DIRECTIONS[4] * radius
    return start + np.concatenate([[[0, 0, 0]], np.cumsum(steps, axis=0)[:-1]])


def cube_spiral(center: np.ndarray, radius: int) -> np.ndarray:
    """All hexes within ``radius`` of ``center``, ring by ring."""
    return np.concatenate([cube_ring(center, k) for k in range(radius + 1)])


def cube_line(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hexes on the straight line from ``a`` to ``b`` inclusive (``distance + 1`` of them).

    A tiny nudge keeps points that fall exactly on an edge rounding consistently.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    n = int(cube_distance(a, b))
    t = np.linspace(0.0, 1.0, n + 1)[:, None] if n else np.zeros((1, 1))
    nudge = np.array([1e-6, 2e-6, -3e-6])
    return cube_round(a + nudge + (b - a) * t)


# --- offset <-> cube --------------------------------------------------------------------------


def oddq_to_cube(col: np.ndarray, row: np.ndarray) -> np.ndarray:
    """Odd-q offset ``(col, row)`` to cube ``(..., 3)``."""
    col = np.asarray(col, dtype=np.int64)
    row = np.asarray(row, dtype=np.int64)
    q = col
    r = row - (col - (col & 1)) // 2
    return np.stack([q, r, -q - r], axis=-1)


def cube_to_oddq(cube: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cube ``(..., 3)`` to odd-q offset ``(col, row)``."""
    cube = np.asarray(cube, dtype=np.int64)
    q, r = cube[..., 0], cube[..., 1]
    return q, r + (q - (q & 1)) // 2


@dataclass(frozen=True)
class HexLayout:
    """Geometry of a 3D hex grid: flat-top hexes of circumradius ``size``, levels ``h_step`` apart.

    Args:
        size: circumradius of a hexagon (m); neighbouring centres are ``sqrt(3) * size`` apart.
        h_step: height of one altitude level (m); level ``k`` has its centre at ``z = k * h_step``.
        offset: how ``(col, row)`` are read, ``"odd-q"`` (default) or ``"axial"``.
    """

    size: float = 5.0
    h_step: float = 10.0
    offset: str = "odd-q"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.size) and self.size > 0):
            raise InvalidInputError(f"HexLayout size must be a positive number, got {self.size}")
        if not (np.isfinite(self.h_step) and self.h_step > 0):
            raise InvalidInputError(f"HexLayout h_step must be positive, got {self.h_step}")
        if self.offset not in OFFSETS:
            raise InvalidInputError(
                f"HexLayout offset must be one of {OFFSETS}, got {self.offset!r}"
            )

    @property
    def hex_area(self) -> float:
        """Area of one hexagon (m²): ``3 * sqrt(3) / 2 * size²``."""
        return 1.5 * SQRT3 * self.size**2

    # -- storage <-> cube
    def to_cube(self, cells: np.ndarray) -> np.ndarray:
        """Planar cube coordinates ``(N, 3)`` of stored cells ``(N, 3)`` (level dropped)."""
        cells = np.asarray(cells, dtype=np.int64)
        if self.offset == "axial":
            q, r = cells[..., 0], cells[..., 1]
            return np.stack([q, r, -q - r], axis=-1)
        return oddq_to_cube(cells[..., 0], cells[..., 1])

    def from_cube(self, cube: np.ndarray, level: np.ndarray) -> np.ndarray:
        """Stored cells ``(N, 3)`` from planar cube coordinates and levels."""
        cube = np.asarray(cube, dtype=np.int64)
        if self.offset == "axial":
            col, row = cube[..., 0], cube[..., 1]
        else:
            col, row = cube_to_oddq(cube)
        level = np.broadcast_to(np.asarray(level, dtype=np.int64), col.shape)
        return np.stack([col, row, level], axis=-1)

    # -- continuous <-> discrete (Eq. 1)
    def cell_to_point(self, cells: np.ndarray) -> np.ndarray:
        """Centres ``(N, 3)`` in metres of stored cells ``(N, 3)``."""
        cells, single = _as_2d(cells, np.int64)
        cube = self.to_cube(cells)
        x = 1.5 * self.size * cube[:, 0]
        y = SQRT3 * self.size * (cube[:, 1] + 0.5 * cube[:, 0])
        z = self.h_step * cells[:, 2]
        return _restore(np.stack([x, y, z], axis=1).astype(np.float64), single)

    def point_to_cell(self, points: np.ndarray) -> np.ndarray:
        """Hex(p) of Eq. 1: the cell ``(N, 3)`` int containing each point ``(N, 3)``.

        Planar part by cube rounding; ``level = round(z / h_step)`` (halves round up).
        """
        points, single = _as_2d(points, np.float64)
        x, y = points[:, 0], points[:, 1]
        # Red Blob's operation order: points exactly on an edge (the dataset has some) then
        # round the same way as in the dataset's own tooling.
        q = (2.0 / 3.0 * x) / self.size
        r = (-1.0 / 3.0 * x + SQRT3 / 3.0 * y) / self.size
        cube = cube_round(np.stack([q, r, -q - r], axis=1))
        level = np.floor(points[:, 2] / self.h_step + 0.5)
        return _restore(self.from_cube(cube, level.astype(np.int64)), single)

    # -- grid relations
    def neighbors(self, cells: np.ndarray) -> np.ndarray:
        """The 8 neighbours of each cell, in ``MOVE_NAMES`` order: ``(N, 3) -> (N, 8, 3)``."""
        cells, single = _as_2d(cells, np.int64)
        planar = self.from_cube(cube_neighbors(self.to_cube(cells)), cells[:, None, 2])
        vertical = cells[:, None, :] + np.array([[0, 0, 1], [0, 0, -1]])
        out = np.concatenate([planar, vertical], axis=1)
        return _restore(out, single)

    def distance(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Grid distance: planar hex distance plus the number of levels between ``a`` and ``b``."""
        a = np.asarray(a, dtype=np.int64)
        b = np.asarray(b, dtype=np.int64)
        planar = cube_distance(self.to_cube(a), self.to_cube(b))
        return planar + np.abs(a[..., 2] - b[..., 2])

    def line(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Cells on the planar hex line from ``a`` to ``b``; the level is interpolated and rounded."""
        a = np.asarray(a, dtype=np.int64)
        b = np.asarray(b, dtype=np.int64)
        cubes = cube_line(self.to_cube(a), self.to_cube(b))
        levels = np.floor(np.linspace(a[2], b[2], len(cubes)) + 0.5).astype(np.int64)
        return self.from_cube(cubes, levels)

    def ring(self, center: np.ndarray, radius: int) -> np.ndarray:
        """Cells at planar distance ``radius`` from ``center``, on its level."""
        center = np.asarray(center, dtype=np.int64)
        return self.from_cube(cube_ring(self.to_cube(center), radius), center[2])

    def rotate(self, cells: np.ndarray, k: int, center: np.ndarray) -> np.ndarray:
        """Rotate cells by ``k`` × 60° about the vertical axis through ``center``; levels unchanged."""
        cells = np.asarray(cells, dtype=np.int64)
        c = self.to_cube(np.asarray(center, dtype=np.int64))
        return self.from_cube(cube_rotate(self.to_cube(cells) - c, k) + c, cells[..., 2])

    def reflect(self, cells: np.ndarray, axis: str, center: np.ndarray) -> np.ndarray:
        """Mirror cells across the cube ``axis`` through ``center``; levels unchanged."""
        cells = np.asarray(cells, dtype=np.int64)
        c = self.to_cube(np.asarray(center, dtype=np.int64))
        return self.from_cube(cube_reflect(self.to_cube(cells) - c, axis) + c, cells[..., 2])

    def corners(self, cells: np.ndarray) -> np.ndarray:
        """Planar corners of each hexagon: ``(N, 3) -> (N, 6, 2)`` (flat-top, corner 0 at +x)."""
        cells, single = _as_2d(cells, np.int64)
        angles = np.deg2rad(60.0 * np.arange(6))
        ring = self.size * np.stack([np.cos(angles), np.sin(angles)], axis=1)
        out = self.cell_to_point(cells)[:, None, :2] + ring
        return _restore(out, single)
