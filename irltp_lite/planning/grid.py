"""Grid planners on a 3D hex world: BFS, Dijkstra, (weighted) A*, greedy best-first, value iteration.

IRL-TP (§3.1) learns from expert trajectories on the 3D hex grid of Eq. 1; here they come from the
classical planners of the paper's related work (A*/Dijkstra [18], RRT [19]). This module holds the
graph searches and the dynamic-programming planner, all on ``world.neighbor_table`` (8 moves: six
planar hex directions, up, down). RRT*, collision checks and smoothing live in
`planning.sampling`, the MIP planner in `planning.mip`; `planning` re-exports all three and
dispatches by name (`planning.plan`).

Cost model shared by every grid planner: a move into cell ``v`` costs ``1 + cell_cost[v]``
(``cell_cost`` = 0 gives unit costs); the cost of a path is the sum over its moves.

It stays whole: every search shares the `Path` type, the cost model and the neighbour-table walk.
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from irltp_lite.errors import InvalidInputError, NoPathError

if TYPE_CHECKING:
    from irltp_lite.geo.world import HexWorld


@dataclass(frozen=True, eq=False)
class Path:
    """A planned path: grid cells plus continuous waypoints.

    Attributes:
        cells: ``(T, 3)`` int64 cells ``(col, row, level)``; for continuous planners Hex(p) of
            each waypoint (consecutive cells may then repeat or be non-adjacent).
        points: ``(T, 3)`` float64 waypoints in metres (cell centres for grid planners).
        cost: the planner's objective: moves + cell costs for grid planners (see module
            docstring), metres for RRT* and smoothed paths.
        planner: name of the planner that produced it (``"astar"``, ``"rrt_star+smooth"``, ...).
        expanded: nodes expanded by the search (0 when not applicable).
        seconds: wall-clock planning time.
    """

    cells: np.ndarray
    points: np.ndarray
    cost: float
    planner: str
    expanded: int = 0
    seconds: float = 0.0

    def __post_init__(self) -> None:
        cells = np.array(self.cells, dtype=np.int64).reshape(-1, 3)
        points = np.array(self.points, dtype=np.float64).reshape(-1, 3)
        if len(cells) != len(points) or len(points) == 0:
            raise InvalidInputError(
                f"Path needs as many cells as points (>= 1), got {len(cells)} and {len(points)}"
            )
        cells.flags.writeable = False
        points.flags.writeable = False
        object.__setattr__(self, "cells", cells)
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "cost", float(self.cost))

    @property
    def length(self) -> float:
        """Sum of the segment lengths between consecutive waypoints (m)."""
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum())

    @property
    def n_steps(self) -> int:
        """Number of segments (``T - 1``)."""
        return len(self.points) - 1


# --- input checks -----------------------------------------------------------------------------


def check_endpoint(world: HexWorld, cell: np.ndarray, name: str) -> np.ndarray:
    """Return ``cell`` as a ``(3,)`` int64 array; raise `InvalidInputError` unless it is free."""
    arr = np.asarray(cell)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)) or np.any(arr != np.round(arr)):
        raise InvalidInputError(
            f"{name} must be a cell of 3 integers, got {np.asarray(cell).tolist()}"
        )
    arr = arr.astype(np.int64)
    if not world.in_bounds(arr):
        raise InvalidInputError(f"{name} cell {arr.tolist()} is outside the grid {world.shape}")
    if not world.is_free(arr):
        raise InvalidInputError(f"{name} cell {arr.tolist()} is inside an obstacle")
    return arr


def step_costs(world: HexWorld, cell_cost: np.ndarray | None) -> np.ndarray:
    """Cost ``(n_cells,)`` of a move into each cell: ``1 + cell_cost`` (validated)."""
    if cell_cost is None:
        return np.ones(world.n_cells)
    cost = np.asarray(cell_cost, dtype=np.float64)
    if cost.shape not in ((world.n_cells,), world.shape):
        raise InvalidInputError(
            f"cell_cost must have shape ({world.n_cells},) or {world.shape}, got {cost.shape}"
        )
    cost = cost.reshape(-1)
    if not np.all(np.isfinite(cost)) or np.any(cost < 0):
        raise InvalidInputError("cell_cost must be finite and >= 0 everywhere")
    return 1.0 + cost


def clearance_cost(clearance: np.ndarray, d_safe: float = 2.0, weight: float = 1.0) -> np.ndarray:
    """Safety penalty per cell from its clearance: ``weight * max(0, d_safe - clearance) / d_safe``.

    Zero for cells at least ``d_safe`` cells from the nearest obstacle, rising linearly to
    ``weight`` at clearance 0. Pass it as ``cell_cost`` to get the clearance-weighted
    ("safety-aware") step cost ``1 + weight * max(0, 1 - clearance / d_safe)``.

    Args:
        clearance: clearance of each cell in cells, any shape (``inf`` = no obstacle anywhere).
        d_safe: clearance (cells) from which a cell is no longer penalised; > 0.
        weight: penalty at clearance 0; >= 0.

    Returns:
        ``(n_cells,)`` float64 penalties (``clearance`` flattened in C order).
    """
    clearance = np.asarray(clearance, dtype=np.float64).reshape(-1)
    if np.isnan(clearance).any():
        raise InvalidInputError("clearance contains NaN")
    if not (d_safe > 0 and weight >= 0):
        raise InvalidInputError(
            f"need d_safe > 0 and weight >= 0, got d_safe={d_safe}, weight={weight}"
        )
    return weight * np.maximum(0.0, d_safe - clearance) / d_safe


def path_cost(world: HexWorld, cells: np.ndarray, *, cell_cost: np.ndarray | None = None) -> float:
    """Cost of a cell path under the grid cost model; `InvalidInputError` if a step is not a move.

    Args:
        world: the hex world.
        cells: ``(T, 3)`` cells, consecutive ones joined by one of the 8 moves.
        cell_cost: optional ``(n_cells,)`` penalties (see module docstring).
    """
    idx = world.index(check_cells(world, cells))
    step = step_costs(world, cell_cost)
    moves_ok = (world.neighbor_table[idx[:-1]] == idx[1:, None]).any(axis=1)
    if not moves_ok.all():
        bad = int(np.argmin(moves_ok))
        raise InvalidInputError(
            f"path step {bad} from {world.cell(idx[bad]).tolist()} is not a move"
        )
    return float(step[idx[1:]].sum())


def check_cells(world: HexWorld, cells: np.ndarray) -> np.ndarray:
    """``(T, 3)`` int64 cells, all inside the grid."""
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
    if not world.in_bounds(cells).all():
        raise InvalidInputError(f"path has cells outside the grid {world.shape}")
    return cells


def _no_path(world: HexWorld, start: np.ndarray, goal: np.ndarray, planner: str) -> NoPathError:
    return NoPathError(
        f"{planner}: no path from start {start.tolist()} to goal {goal.tolist()} "
        f"in a {world.shape} world with {int(world.occupancy.sum())} obstacles"
    )


def grid_path(
    world: HexWorld, order: list[int], cost: float, planner: str, expanded: int, t0: float
) -> Path:
    """A `Path` through flat indices ``order`` with cell centres as waypoints."""
    cells = world.cell(np.asarray(order, dtype=np.int64))
    points = world.layout.cell_to_point(cells)
    return Path(cells, points, cost, planner, expanded, time.perf_counter() - t0)


def _walk_back(parent: np.ndarray | list, goal: int) -> list[int]:
    order = [goal]
    while parent[order[-1]] >= 0:
        order.append(int(parent[order[-1]]))
    return order[::-1]


# --- graph search -----------------------------------------------------------------------------


def bfs(world: HexWorld, start: np.ndarray, goal: np.ndarray) -> Path:
    """Breadth-first search: a fewest-moves path, one frontier layer per vectorised pass.

    Args:
        world: the hex world.
        start, goal: ``(3,)`` free cells.

    Returns:
        `Path` with ``cost`` = number of moves.

    Raises:
        InvalidInputError: start/goal outside the grid or in an obstacle.
        NoPathError: the goal is not reachable.
    """
    t0 = time.perf_counter()
    start, goal = check_endpoint(world, start, "start"), check_endpoint(world, goal, "goal")
    table = world.neighbor_table
    s, g = int(world.index(start)), int(world.index(goal))
    parent = np.full(world.n_cells, -1, dtype=np.int64)
    seen = np.zeros(world.n_cells, dtype=bool)
    seen[s] = True
    frontier, expanded = np.array([s]), 0
    while frontier.size and not seen[g]:
        expanded += frontier.size
        nxt = table[frontier].ravel()
        src = np.repeat(frontier, table.shape[1])
        keep = nxt >= 0
        nxt, src = nxt[keep], src[keep]
        keep = ~seen[nxt]
        frontier, first = np.unique(nxt[keep], return_index=True)
        parent[frontier] = src[keep][first]  # first frontier cell to reach each new cell
        seen[frontier] = True
    if not seen[g]:
        raise _no_path(world, start, goal, "bfs")
    order = _walk_back(parent, g)
    return grid_path(world, order, len(order) - 1, "bfs", expanded, t0)


def _best_first(
    world: HexWorld,
    start: np.ndarray,
    goal: np.ndarray,
    cell_cost: np.ndarray | None,
    g_weight: float,
    h_weight: float,
    planner: str,
) -> Path:
    """Best-first search with priority ``g_weight * g + h_weight * h`` (closed set, no reopening).

    ``h`` = grid distance to the goal × the cheapest step cost: admissible and consistent, since a
    move changes the grid distance by at most 1 and costs at least that much.
    """
    t0 = time.perf_counter()
    start, goal = check_endpoint(world, start, "start"), check_endpoint(world, goal, "goal")
    step_arr = step_costs(world, cell_cost)
    s, t = int(world.index(start)), int(world.index(goal))
    table = world.neighbor_table
    step = step_arr.tolist()
    if h_weight:
        h = (world.layout.distance(world.all_cells(), goal) * step_arr.min()).tolist()
    else:
        h = [0.0] * world.n_cells
    g = [np.inf] * world.n_cells
    parent = [-1] * world.n_cells
    closed = [False] * world.n_cells
    g[s] = 0.0
    heap = [(h_weight * h[s], 0, s)]  # (priority, tie counter, cell); the counter keeps FIFO ties
    counter, expanded = 1, 0
    while heap:
        _, _, u = heapq.heappop(heap)
        if closed[u]:
            continue  # a stale entry: u was already expanded with a smaller priority
        closed[u] = True
        if u == t:
            break
        expanded += 1
        g_u = g[u]
        for v in table[u].tolist():
            if v < 0 or closed[v]:
                continue
            cand = g_u + step[v]
            if cand < g[v]:
                g[v], parent[v] = cand, u
                heapq.heappush(heap, (g_weight * cand + h_weight * h[v], counter, v))
                counter += 1
    if not closed[t]:
        raise _no_path(world, start, goal, planner)
    return grid_path(world, _walk_back(parent, t), g[t], planner, expanded, t0)


def dijkstra(
    world: HexWorld, start: np.ndarray, goal: np.ndarray, *, cell_cost: np.ndarray | None = None
) -> Path:
    """Dijkstra's algorithm: a least-cost path (moves cost ``1 + cell_cost[next]``).

    Args:
        world: the hex world.
        start, goal: ``(3,)`` free cells.
        cell_cost: optional ``(n_cells,)`` (or grid-shaped) penalties >= 0, e.g. `clearance_cost`.

    Returns:
        `Path`; ``expanded`` counts the cells whose moves were relaxed.

    Raises:
        InvalidInputError: bad start/goal/cell_cost.
        NoPathError: the goal is not reachable.
    """
    return _best_first(world, start, goal, cell_cost, 1.0, 0.0, "dijkstra")


def astar(
    world: HexWorld,
    start: np.ndarray,
    goal: np.ndarray,
    *,
    cell_cost: np.ndarray | None = None,
    weight: float = 1.0,
) -> Path:
    """Weighted A*: priority ``g + weight * h``, ``h = layout.distance(cell, goal) * min step cost``.

    With ``weight = 1`` the heuristic is admissible and consistent, so the path is optimal; with
    ``weight > 1`` the cost is at most ``weight`` × optimal and fewer cells are expanded.

    Args:
        world: the hex world.
        start, goal: ``(3,)`` free cells.
        cell_cost: optional ``(n_cells,)`` (or grid-shaped) penalties >= 0.
        weight: heuristic inflation, >= 1 for the bound above (any value >= 0 is accepted).

    Raises:
        InvalidInputError: bad start/goal/cell_cost/weight.
        NoPathError: the goal is not reachable.
    """
    if not (np.isfinite(weight) and weight >= 0):
        raise InvalidInputError(f"astar weight must be finite and >= 0, got {weight}")
    return _best_first(world, start, goal, cell_cost, 1.0, float(weight), "astar")


def greedy_best_first(world: HexWorld, start: np.ndarray, goal: np.ndarray) -> Path:
    """Greedy best-first search: expand the cell nearest the goal (priority ``h`` only).

    Fast but not optimal; ``cost`` is the number of moves of the path found.

    Raises:
        InvalidInputError: bad start/goal.
        NoPathError: the goal is not reachable.
    """
    return _best_first(world, start, goal, None, 0.0, 1.0, "greedy_best_first")


def dijkstra_distances(
    world: HexWorld,
    source: np.ndarray,
    *,
    cell_cost: np.ndarray | None = None,
    to_source: bool = False,
) -> np.ndarray:
    """Least cost ``(n_cells,)`` from ``source`` to every cell (``np.inf`` = unreachable).

    With ``to_source=True`` it is the cost from every cell *to* ``source`` (the cost-to-go that
    `value_iteration` computes): the search runs on the reversed graph, where entering ``v``
    is paid when leaving it. The move relation is symmetric between free cells, so the
    reversed graph uses the same neighbour table.
    """
    source = check_endpoint(world, source, "source")
    step = step_costs(world, cell_cost)
    table = world.neighbor_table
    dist = np.full(world.n_cells, np.inf)
    s = int(world.index(source))
    dist[s] = 0.0
    heap = [(0.0, s)]
    while heap:
        d_u, u = heapq.heappop(heap)
        if d_u > dist[u]:
            continue
        nbrs = table[u][table[u] >= 0]
        cand = d_u + (step[u] if to_source else step[nbrs])
        better = cand < dist[nbrs]
        cand = np.broadcast_to(cand, nbrs.shape)[better]
        dist[nbrs[better]] = cand
        for d_v, v in zip(cand.tolist(), nbrs[better].tolist(), strict=True):
            heapq.heappush(heap, (d_v, v))
    return dist


# --- dynamic programming ----------------------------------------------------------------------


def _move_costs(world: HexWorld, cell_cost: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """``(idx, cost)``, both ``(n_cells, 8)``: next index (0 where invalid) and move cost (inf)."""
    table = world.neighbor_table
    valid = table >= 0
    idx = np.where(valid, table, 0)
    return idx, np.where(valid, step_costs(world, cell_cost)[idx], np.inf)


def value_iteration(
    world: HexWorld, goal: np.ndarray, *, cell_cost: np.ndarray | None = None
) -> np.ndarray:
    """Cost-to-go ``V (n_cells,)`` to ``goal`` by synchronous Bellman backups.

    ``V(s) = min_a [c(s') + V(s')]`` with ``s' = next(s, a)`` over the 8 moves and ``V(goal) = 0``,
    vectorised over all cells at once; it stops at the exact fixed point, reached after at most
    ``n_cells`` sweeps (Bellman-Ford: costs are positive). ``np.inf`` marks obstacles and cells
    that cannot reach the goal.

    Raises:
        InvalidInputError: goal outside the grid or in an obstacle, bad cell_cost.
    """
    goal = check_endpoint(world, goal, "goal")
    g = int(world.index(goal))
    idx, cost = _move_costs(world, cell_cost)
    V = np.full(world.n_cells, np.inf)  # V[s]
    V[g] = 0.0
    for _ in range(world.n_cells):
        # Bellman backup, min over the 8 moves: (n_cells, 8) -> (n_cells,)
        V_new = (cost + V[idx]).min(axis=1)
        V_new[g] = 0.0
        if np.array_equal(V_new, V):
            break
        V = V_new
    return V


def dp_path(
    world: HexWorld, start: np.ndarray, goal: np.ndarray, *, cell_cost: np.ndarray | None = None
) -> Path:
    """Follow the greedy descent of the `value_iteration` cost-to-go from ``start`` to ``goal``.

    Each step takes ``argmin_a [c(s') + V(s')]`` (ties: first move in ``MOVE_NAMES`` order); V drops
    by at least 1 a step, so the walk ends at the goal with the optimal cost.

    Raises:
        InvalidInputError: bad start/goal/cell_cost.
        NoPathError: the goal is not reachable.
    """
    t0 = time.perf_counter()
    start = check_endpoint(world, start, "start")
    V = value_iteration(world, goal, cell_cost=cell_cost)
    goal = np.asarray(goal, dtype=np.int64)
    s, t = int(world.index(start)), int(world.index(goal))
    if not np.isfinite(V[s]):
        raise _no_path(world, start, goal, "dp")
    idx, cost = _move_costs(world, cell_cost)
    order, total = [s], 0.0
    while order[-1] != t and len(order) <= world.n_cells:
        u = order[-1]
        a = int(np.argmin(cost[u] + V[idx[u]]))
        total += cost[u, a]
        order.append(int(idx[u, a]))
    return grid_path(world, order, total, "dp", 0, t0)
