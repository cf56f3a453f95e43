"""Offline shortest path on a hex world as a mixed-integer program (network flow, `scipy.optimize.milp`).

The IRL-TP paper compares its planner with classical offline planners (§2); this one states the
grid shortest-path problem as a 0/1 flow: one unit of flow leaves the start and enters the goal,
binary ``x_e`` marks the moves used, and the cost model is the one of `irltp_lite.planning`
(a move into ``v`` costs ``1 + cell_cost[v]``).
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np
from scipy import sparse
from scipy.optimize import Bounds, LinearConstraint, milp

from irltp_lite.errors import InvalidInputError, NoPathError
from irltp_lite.planning.grid import Path, astar, check_endpoint, grid_path, step_costs

if TYPE_CHECKING:
    from irltp_lite.geo.world import HexWorld


def corridor_cells(world: HexWorld, path_cells: np.ndarray, k: int) -> np.ndarray:
    """Bool ``(n_cells,)``: free cells within ``k`` moves of any cell of ``path_cells (T, 3)``.

    A multi-source breadth-first search, one vectorised layer per pass.
    """
    table = world.neighbor_table
    inside = np.zeros(world.n_cells, dtype=bool)
    frontier = np.unique(world.index(path_cells))
    inside[frontier] = True
    for _ in range(k):
        nxt = table[frontier].ravel()
        nxt = np.unique(nxt[nxt >= 0])
        frontier = nxt[~inside[nxt]]
        inside[frontier] = True
    return inside


def mip_plan(
    world: HexWorld,
    start: np.ndarray,
    goal: np.ndarray,
    *,
    cell_cost: np.ndarray | None = None,
    corridor: int | None = None,
    max_cells: int = 4000,
    time_limit: float | None = None,
) -> Path:
    """Least-cost path from a binary network-flow MIP solved by HiGHS (`scipy.optimize.milp`).

    ``min sum_e c_e x_e`` subject to flow conservation ``sum_out x - sum_in x = [v = start] -
    [v = goal]`` at every node (a sparse ``(n_nodes, n_edges)`` incidence matrix), ``x_e in
    {0, 1}``; ``c_e = 1 + cell_cost[head of e]``. Costs are positive, so an optimum has no
    cycles and its edges form one start-goal path. The flow matrix is totally unimodular, so
    the LP relaxation is already integral; the binaries make the model the textbook one.

    Big worlds are restricted to a corridor: when ``corridor`` is given, or the world has more
    than ``max_cells`` free cells, the nodes are the free cells within ``corridor`` (default 3)
    moves of the `astar` path. The result is then optimal within the corridor only, which
    still contains the A* path, so its cost is never above A*'s.

    Args:
        world: the hex world.
        start, goal: ``(3,)`` free cells.
        cell_cost: optional ``(n_cells,)`` (or grid-shaped) penalties >= 0.
        corridor: corridor half-width in moves, or None for the whole free space when it has
            at most ``max_cells`` cells.
        max_cells: largest free space solved whole.
        time_limit: optional solver time limit (s).

    Returns:
        `Path` named ``"mip"`` (``expanded`` = 0).

    Raises:
        InvalidInputError: bad start/goal/cell_cost/corridor.
        NoPathError: the goal is not reachable (the MIP is infeasible).
    """

    t0 = time.perf_counter()
    start, goal = check_endpoint(world, start, "start"), check_endpoint(world, goal, "goal")
    step = step_costs(world, cell_cost)
    s, t = int(world.index(start)), int(world.index(goal))
    if s == t:
        return grid_path(world, [s], 0.0, "mip", 0, t0)
    if corridor is not None and corridor < 0:
        raise InvalidInputError(f"corridor must be >= 0 moves, got {corridor}")
    if corridor is None and (~world.occupancy).sum() <= max_cells:
        inside = ~world.occupancy.reshape(-1)
    else:
        guide = astar(world, start, goal, cell_cost=cell_cost)
        inside = corridor_cells(world, guide.cells, 3 if corridor is None else corridor)
    nodes = np.flatnonzero(inside)
    local = np.full(world.n_cells, -1, dtype=np.int64)
    local[nodes] = np.arange(len(nodes))
    heads = world.neighbor_table[nodes]  # (n_nodes, 8) flat indices
    ok = heads >= 0
    ok[ok] = inside[heads[ok]]
    tail = np.repeat(nodes, ok.sum(axis=1))  # edges e = (tail -> head), row-major over moves
    head = heads[ok]
    n_nodes, n_edges = len(nodes), len(head)
    rows = np.concatenate([local[tail], local[head]])
    cols = np.concatenate([np.arange(n_edges), np.arange(n_edges)])
    vals = np.concatenate([np.ones(n_edges), -np.ones(n_edges)])
    incidence = sparse.csr_array((vals, (rows, cols)), shape=(n_nodes, n_edges))
    supply = np.zeros(n_nodes)
    supply[local[s]], supply[local[t]] = 1.0, -1.0  # one unit out of the start, into the goal
    res = milp(
        step[head],
        constraints=LinearConstraint(incidence, supply, supply),
        integrality=np.ones(n_edges),
        bounds=Bounds(0.0, 1.0),
        options={} if time_limit is None else {"time_limit": float(time_limit)},
    )
    if res.x is None:
        if res.status == 2:  # infeasible: no flow from start to goal
            raise NoPathError(
                f"mip: no path from start {start.tolist()} to goal {goal.tolist()} "
                f"in a {world.shape} world with {int(world.occupancy.sum())} obstacles"
            )
        raise NoPathError(f"mip: solver stopped without a solution ({res.message})")
    used = res.x > 0.5
    succ = dict(zip(tail[used].tolist(), head[used].tolist(), strict=True))
    order = [s]
    while order[-1] != t and len(order) <= n_nodes:
        order.append(succ[order[-1]])
    cost = float(np.cumsum(step[order[1:]])[-1])
    return grid_path(world, order, cost, "mip", 0, t0)
