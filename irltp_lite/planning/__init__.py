"""Planners on the 3D hex grid: graph searches and DP (`grid`), RRT* and smoothing (`sampling`),
a MIP (`mip`); `plan` runs one by name (IRL-TP §3.1, the related work's A*/Dijkstra and RRT).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from irltp_lite.errors import InvalidInputError
from irltp_lite.planning.grid import (
    Path,
    astar,
    bfs,
    check_cells,
    check_endpoint,
    clearance_cost,
    dijkstra,
    dijkstra_distances,
    dp_path,
    greedy_best_first,
    grid_path,
    path_cost,
    step_costs,
    value_iteration,
)
from irltp_lite.planning.mip import mip_plan
from irltp_lite.planning.sampling import (
    RRTTree,
    path_free,
    rrt_star,
    rrt_star_tree,
    segment_free,
    segments_free,
    shortcut,
    smooth_path,
)

if TYPE_CHECKING:
    from irltp_lite.geo.world import HexWorld

PLANNERS = {
    "bfs": bfs,
    "dijkstra": dijkstra,
    "astar": astar,
    "greedy_best_first": greedy_best_first,
    "dp": dp_path,
    "mip": mip_plan,
    "rrt_star": rrt_star,
}
PLANNER_NAMES = tuple(PLANNERS)
"""Names accepted by `plan` (e.g. for a command-line ``--planner`` option)."""


def plan(
    world: HexWorld, start: np.ndarray, goal: np.ndarray, method: str = "astar", **kwargs: Any
) -> Path:
    """Run the planner called ``method`` (one of `PLANNER_NAMES`) with its keyword arguments.

    Raises:
        InvalidInputError: unknown ``method`` (or bad inputs, as the planner itself).
        NoPathError: as the planner itself.
    """
    if method not in PLANNERS:
        raise InvalidInputError(f"unknown planner {method!r}; use one of {list(PLANNER_NAMES)}")
    return PLANNERS[method](world, start, goal, **kwargs)


__all__ = [
    "PLANNER_NAMES",
    "Path",
    "RRTTree",
    "astar",
    "bfs",
    "check_cells",
    "check_endpoint",
    "clearance_cost",
    "dijkstra",
    "dijkstra_distances",
    "dp_path",
    "greedy_best_first",
    "grid_path",
    "mip_plan",
    "path_cost",
    "path_free",
    "plan",
    "rrt_star",
    "rrt_star_tree",
    "segment_free",
    "segments_free",
    "shortcut",
    "smooth_path",
    "step_costs",
    "value_iteration",
]
