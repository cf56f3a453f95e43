"""Validate the published IRL-TP expert cases: the counts of docs/dataset.md, reproduced from the files.

The IRL-TP article's dataset (``buinghia3101/UAV_Dataset``) stores cells as ``(col, row,
level)`` without saying how to read ``(col, row)``. The counts below make the consequences
visible: under the topology layout the expert's moves are (or are not) adjacent and shortest,
and under the smooth paths' own geometry (odd-q for the published files) the continuous flights
do (or do not) stay out of obstacle cells. Everything is vectorised over all cases at once except
one breadth-first search per case.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from irltp_lite.datasets.cases import Case, CaseSet, load_cases, step_pairs
from irltp_lite.geo.hexgrid import SQRT3, HexLayout
from irltp_lite.geo.world import bfs_distances

BOUNDARY_EPS = 1e-6  # m: a point this close to a cell's edge or level face touches both cells


def shortest_flags(cases: list[Case]) -> np.ndarray:
    """Bool ``(n_cases,)``: the expert path is an exact shortest path under its case's layout.

    A path counts when every step is one of the 8 moves of ``case.layout`` (6 planar
    neighbours, up, down; all its cells are free, `load_cases` guarantees it) and its number of
    steps equals the breadth-first-search distance from start to goal on ``case.world``
    (unit step cost). A path with a non-adjacent step is not a path of that graph, so it never
    counts, even when its step count happens to equal the distance.
    """
    if not cases:
        return np.zeros(0, dtype=bool)
    a, b = step_pairs([c.path for c in cases])
    owner = np.repeat(np.arange(len(cases)), [c.n_steps for c in cases])
    offsets = np.array([c.layout.offset for c in cases])[owner]
    adjacent = np.ones(len(a), dtype=bool)
    for offset in np.unique(offsets):
        sel = offsets == offset
        adjacent[sel] = HexLayout(offset=str(offset)).distance(a[sel], b[sel]) == 1
    all_adjacent = np.ones(len(cases), dtype=bool)
    np.logical_and.at(all_adjacent, owner, adjacent)
    flags = np.zeros(len(cases), dtype=bool)
    for i in np.flatnonzero(all_adjacent):  # one BFS per case (bfs_distances is vectorised)
        world = cases[i].world
        dist = bfs_distances(world, cases[i].start)[world.index(cases[i].goal)]
        flags[i] = dist == cases[i].n_steps
    return flags


def smooth_cells(
    points: np.ndarray, h_step: np.ndarray, size: np.ndarray, geometry: str
) -> np.ndarray:
    """Hex(p) of Eq. 1 for smooth-path points ``(N, 3)`` with per-point ``h_step``, ``size`` ``(N,)``.

    Several dozen published points lie exactly on a hex edge, so the last bits of the arithmetic
    decide their cell; `HexLayout.point_to_cell` follows the Red Blob guide's operation order,
    which reproduces the figures of docs/dataset.md. ``smooth_points_on_obstacle_boundary`` counts the
    points whose answer depends on it.
    """
    cells = np.empty(points.shape, dtype=np.int64)
    pairs = np.stack([size, h_step], axis=1)
    for s, h in np.unique(pairs, axis=0):  # one layout per distinct geometry (one in practice)
        rows = np.all(pairs == (s, h), axis=1)
        cells[rows] = HexLayout(size=s, h_step=h, offset=geometry).point_to_cell(points[rows])
    return cells


class _Occupancy:
    """Obstacles of many cases in one flat bool array, looked up with a per-cell case index."""

    def __init__(self, cases: list[Case]) -> None:
        self.shapes = np.array([c.shape for c in cases], dtype=np.int64).reshape(-1, 3)
        sizes = self.shapes.prod(axis=1)
        self.base = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
        self.flat = np.zeros(int(sizes.sum()), dtype=bool)
        if cases:
            obstacles = np.concatenate([c.obstacles for c in cases])
            owner = np.repeat(np.arange(len(cases)), [len(c.obstacles) for c in cases])
            self.flat[self._index(obstacles, owner)] = True

    def _index(self, cells: np.ndarray, owner: np.ndarray) -> np.ndarray:
        shp = self.shapes[owner]
        return (
            self.base[owner]
            + (cells[..., 0] * shp[..., 1] + cells[..., 1]) * shp[..., 2]
            + cells[..., 2]
        )

    def inside(self, cells: np.ndarray, owner: np.ndarray) -> np.ndarray:
        """Bool per cell ``(..., 3)``: inside its case's grid."""
        return np.all((cells >= 0) & (cells < self.shapes[owner]), axis=-1)

    def blocked(self, cells: np.ndarray, owner: np.ndarray) -> np.ndarray:
        """Bool per cell ``(..., 3)``: inside its case's grid and an obstacle there."""
        inside = self.inside(cells, owner)
        clipped = np.clip(cells, 0, self.shapes[owner] - 1)
        return inside & self.flat[self._index(clipped, owner)]


def _on_obstacle_boundary(
    points: np.ndarray,
    cells: np.ndarray,
    owner: np.ndarray,
    h_step: np.ndarray,
    size: np.ndarray,
    geometry: str,
    occ: _Occupancy,
) -> np.ndarray:
    """Bool ``(N,)``: the point touches (within `BOUNDARY_EPS`) an obstacle cell and a cell that
    is not one, so which of them "contains" it is a tie-break, not geometry."""
    layout = HexLayout(offset=geometry)  # centres scale linearly with the size: 5 -> size
    scale = (size / layout.size)[:, None]
    own = layout.cell_to_point(cells)[:, :2] * scale
    frac = points[:, 2] / h_step - cells[:, 2]  # in [-0.5, 0.5)
    tol = BOUNDARY_EPS / h_step
    # Only points beyond the inradius can lie on an edge; only |frac| ~ 0.5 on a level face.
    inradius = SQRT3 / 2.0 * size
    maybe = (np.linalg.norm(points[:, :2] - own, axis=1) >= inradius - BOUNDARY_EPS) | (
        np.abs(frac) >= 0.5 - tol
    )
    idx = np.flatnonzero(maybe)
    planar = np.concatenate([cells[idx, None], layout.neighbors(cells[idx])[:, :6]], axis=1)
    centres = layout.cell_to_point(planar.reshape(-1, 3)).reshape(planar.shape)[..., :2]
    dist = np.linalg.norm(centres * scale[idx, :, None] - points[idx, None, :2], axis=2)
    near = dist <= dist[:, :1] + BOUNDARY_EPS  # (M, 7): own hex and the equally near ones
    touched_obstacle = np.zeros(len(idx), dtype=bool)
    touched_other = np.zeros(len(idx), dtype=bool)
    faces = (
        (0, np.ones(len(idx), bool)),
        (1, frac[idx] >= 0.5 - tol[idx]),
        (-1, frac[idx] <= -0.5 + tol[idx]),
    )
    for dl, on_face in faces:  # own level, the level above, the level below
        mask = near & on_face[:, None]
        blocked = occ.blocked(planar + np.array([0, 0, dl]), owner[idx, None])
        touched_obstacle |= (mask & blocked).any(axis=1)
        touched_other |= (mask & ~blocked).any(axis=1)
    out = np.zeros(len(points), dtype=bool)
    out[idx] = touched_obstacle & touched_other
    return out


def smooth_point_counts(cases: list[Case]) -> dict[str, int]:
    """Where the smooth paths' points fall, in the cases' smooth geometry (`Case.geometry`).

    Returns:
        ``smooth_paths_entering_obstacles``: cases with at least one point whose cell Hex(p)
        (`smooth_cells`) is an obstacle; ``smooth_points_in_obstacles``: the number of such
        points; ``smooth_points_outside_grid``: points whose cell lies outside the grid;
        ``smooth_points_on_obstacle_boundary``: points within `BOUNDARY_EPS` of a face shared
        by an obstacle cell and a non-obstacle cell (their count depends on a tie-break).
    """
    if not cases:
        return dict.fromkeys(
            (
                "smooth_paths_entering_obstacles",
                "smooth_points_in_obstacles",
                "smooth_points_outside_grid",
                "smooth_points_on_obstacle_boundary",
            ),
            0,
        )
    geometry = cases[0].geometry
    points = np.concatenate([c.smooth_path for c in cases])
    owner = np.repeat(np.arange(len(cases)), [len(c.smooth_path) for c in cases])
    h_step = np.array([c.h_step for c in cases])[owner]
    size = np.array([c.layout.size for c in cases])[owner]
    occ = _Occupancy(cases)
    cells = smooth_cells(points, h_step, size, geometry)
    hit = occ.blocked(cells, owner)
    boundary = _on_obstacle_boundary(points, cells, owner, h_step, size, geometry, occ)
    per_case = np.bincount(owner[hit], minlength=len(cases))
    return {
        "smooth_paths_entering_obstacles": int((per_case > 0).sum()),
        "smooth_points_in_obstacles": int(hit.sum()),
        "smooth_points_outside_grid": int((~occ.inside(cells, owner)).sum()),
        "smooth_points_on_obstacle_boundary": int(boundary.sum()),
    }


def validate(data: str | Path | CaseSet, layout: str | None = None) -> dict:
    """Check a set of cases and count what docs/dataset.md reports.

    Args:
        data: a spec ``PATH[:LO-HI]`` (loaded non-strictly) or an already loaded `CaseSet`.
        layout: topology offset ``"axial"`` / ``"odd-q"``; None keeps a CaseSet's layout or
            picks automatically when loading.

    Returns:
        A dict with (docs/architecture.md, the CLI contract) ``cases`` (valid cases), ``path_steps`` (Σ ``len(path) - 1``),
        ``vertical_steps`` (steps with the same ``(col, row)`` and ``|Δlevel| = 1``),
        ``non_adjacent_steps`` (steps that are none of the 8 moves under ``layout``: planar hex
        distance + ``|Δlevel|`` ≠ 1), ``expert_paths_shortest`` (see `shortest_flags`),
        ``smooth_paths_entering_obstacles``, ``smooth_points_in_obstacles`` (see
        `smooth_point_counts`; the smooth geometry does not depend on ``layout``),
        ``invalid_cases`` (``{case, file, reason}`` per rejected file); and the extras
        ``layout``, ``layout_note``, ``smooth_points_outside_grid``,
        ``smooth_points_on_obstacle_boundary``.
    """
    if isinstance(data, CaseSet):
        cs = data if layout is None or layout == data.layout else data.with_layout(layout)
    else:
        cs = load_cases(data, layout)
    cases = cs.cases
    steps = vertical = 0
    if cases:
        a, b = step_pairs([c.path for c in cases])
        d = b - a
        steps = len(d)
        vertical = int(((d[:, 0] == 0) & (d[:, 1] == 0) & (np.abs(d[:, 2]) == 1)).sum())
    smooth = smooth_point_counts(cases)
    return {
        "cases": len(cases),
        "path_steps": steps,
        "vertical_steps": vertical,
        "non_adjacent_steps": cs.non_adjacent.get(cs.layout, 0),
        "expert_paths_shortest": int(shortest_flags(cases).sum()),
        "smooth_paths_entering_obstacles": smooth["smooth_paths_entering_obstacles"],
        "smooth_points_in_obstacles": smooth["smooth_points_in_obstacles"],
        "invalid_cases": list(cs.invalid),
        "layout": cs.layout,
        "layout_note": cs.layout_note,
        "smooth_points_outside_grid": smooth["smooth_points_outside_grid"],
        "smooth_points_on_obstacle_boundary": smooth["smooth_points_on_obstacle_boundary"],
    }


def describe(cs: CaseSet) -> dict:
    """A short description: case count and ids, grid sizes, path and obstacle statistics."""
    cases = cs.cases
    lengths = np.array([len(c.path) for c in cases]) if cases else np.zeros(0)
    grids: dict[str, int] = {}
    for c in cases:
        key = "x".join(map(str, c.shape)) + f" (h_step {c.h_step:g})"
        grids[key] = grids.get(key, 0) + 1
    return {
        "source": cs.source,
        "cases": len(cases),
        "invalid": len(cs.invalid),
        "case_ids": [cases[0].case_id, cases[-1].case_id] if cases else [],
        "grids": grids,
        "path_cells_mean": float(lengths.mean()) if cases else 0.0,
        "path_cells_min": int(lengths.min()) if cases else 0,
        "path_cells_max": int(lengths.max()) if cases else 0,
        "obstacles_mean": float(np.mean([len(c.obstacles) for c in cases])) if cases else 0.0,
        "smooth_points_per_case": sorted({len(c.smooth_path) for c in cases}),
        "layout": cs.layout,
        "geometry": cs.geometry,
        "layout_note": cs.layout_note,
    }


def format_summary(report: dict) -> str:
    """Human-readable lines for a `validate` report."""
    n = report["path_steps"]
    lines = [
        f"cases: {report['cases']} valid, {len(report['invalid_cases'])} invalid",
        f"layout: {report['layout_note']}",
        f"expert steps: {n} ({report['vertical_steps']} vertical, "
        f"{report['non_adjacent_steps']} non-adjacent under '{report['layout']}')",
        f"expert paths that are exact shortest paths: {report['expert_paths_shortest']} of {report['cases']}",
        f"smooth paths entering obstacle cells: {report['smooth_paths_entering_obstacles']} "
        f"({report['smooth_points_in_obstacles']} points; "
        f"{report['smooth_points_on_obstacle_boundary']} points lie on an obstacle's boundary)",
        f"smooth points outside the grid: {report['smooth_points_outside_grid']}",
    ]
    for bad in report["invalid_cases"][:20]:
        lines.append(f"  invalid {bad['file']}: {bad['reason']}")
    if len(report["invalid_cases"]) > 20:
        lines.append(f"  ... and {len(report['invalid_cases']) - 20} more invalid files")
    return "\n".join(lines)
