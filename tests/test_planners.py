"""Planners: agreement between searches, DP and MIP, brute-force optimality, collision-free
continuous paths, smoothing, and errors."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from irltp_lite import planning as P
from irltp_lite.errors import InvalidInputError, NoPathError
from irltp_lite.geo.hexgrid import HexLayout
from irltp_lite.geo.world import HexWorld, bfs_distances, make_scenario
from irltp_lite.planning.mip import corridor_cells

SHAPES = [(6, 6, 3), (7, 5, 4), (8, 8, 2)]
DENSITIES = ["simple", "medium", "dense", 0.2]
CASES = [(SHAPES[i % 3], DENSITIES[i % 4], seed) for i, seed in enumerate(range(10))]
DENSE_STEP = 0.01 * 5.0  # dense sub-sampling (m) for the independent collision check


def scenario(shape, density, seed, layout=None):
    sc = make_scenario(shape, density, seed, layout=layout)
    return sc.world, sc.start, sc.goal


def random_cost(world, seed):
    return np.random.default_rng(seed).uniform(0.0, 3.0, world.n_cells)


def assert_valid_grid_path(world, path, start, goal, cell_cost=None):
    np.testing.assert_array_equal(path.cells[0], start)
    np.testing.assert_array_equal(path.cells[-1], goal)
    assert world.is_free(path.cells).all()
    np.testing.assert_allclose(path.points, world.layout.cell_to_point(path.cells))
    # recomputing the cost also checks that every step is one of the 8 moves
    assert P.path_cost(world, path.cells, cell_cost=cell_cost) == pytest.approx(path.cost, abs=1e-9)


AXIAL = HexLayout(offset="axial")
SMALL = HexLayout(size=3.0, h_step=4.0)


@pytest.mark.parametrize(
    "shape,density,seed,layout", [(*c, None) for c in CASES] + [((6, 6, 3), "dense", 7, AXIAL)]
)
def test_unit_cost_planners_agree_with_bfs_distances(shape, density, seed, layout):
    world, start, goal = scenario(shape, density, seed, layout)
    shortest = bfs_distances(world, start)[world.index(goal)]
    assert shortest > 0
    for plan in (P.bfs, P.dijkstra, P.astar, P.dp_path, P.mip_plan):
        path = plan(world, start, goal)
        assert_valid_grid_path(world, path, start, goal)
        assert path.cost == shortest, path.planner
        assert path.n_steps == shortest
    greedy = P.greedy_best_first(world, start, goal)
    assert_valid_grid_path(world, greedy, start, goal)
    assert greedy.cost >= shortest


@pytest.mark.parametrize("shape,density,seed", CASES)
def test_astar_dp_mip_match_dijkstra_with_cell_costs(shape, density, seed):
    world, start, goal = scenario(shape, density, seed)
    cost = random_cost(world, seed)
    ref = P.dijkstra(world, start, goal, cell_cost=cost)
    assert_valid_grid_path(world, ref, start, goal, cost)
    star = P.astar(world, start, goal, cell_cost=cost)
    assert_valid_grid_path(world, star, start, goal, cost)
    assert star.cost == pytest.approx(ref.cost, abs=1e-9)
    assert star.expanded <= ref.expanded
    dp = P.dp_path(world, start, goal, cell_cost=cost)
    assert_valid_grid_path(world, dp, start, goal, cost)
    assert dp.cost == pytest.approx(ref.cost, abs=1e-9)
    for corridor in (None, 1):
        mip = P.mip_plan(world, start, goal, cell_cost=cost, corridor=corridor)
        assert_valid_grid_path(world, mip, start, goal, cost)
        assert mip.cost <= star.cost + 1e-9
        assert mip.cost == pytest.approx(star.cost, abs=1e-9)
    # weighted A*: never better than optimal, never worse than weight x optimal
    weighted = P.astar(world, start, goal, cell_cost=cost, weight=2.0)
    assert_valid_grid_path(world, weighted, start, goal, cost)
    assert ref.cost - 1e-9 <= weighted.cost <= 2.0 * ref.cost + 1e-9


@pytest.mark.parametrize("shape,density,seed", CASES[:6])
def test_value_iteration_equals_dijkstra_cost_to_go(shape, density, seed):
    world, _, goal = scenario(shape, density, seed)
    # unit costs: exactly the BFS distances (unreachable / obstacle = inf)
    V = P.value_iteration(world, goal)
    d = bfs_distances(world, goal).astype(float)
    np.testing.assert_array_equal(V, np.where(d < 0, np.inf, d))
    # random costs: the reversed-graph Dijkstra, for every cell at once
    cost = random_cost(world, seed + 100)
    V = P.value_iteration(world, goal, cell_cost=cost)
    D = P.dijkstra_distances(world, goal, cell_cost=cost, to_source=True)
    np.testing.assert_array_equal(np.isinf(V), np.isinf(D))
    np.testing.assert_allclose(V[np.isfinite(V)], D[np.isfinite(D)], rtol=0, atol=1e-9)
    # direction check: V(s) is the cost of going from s to the goal, not from the goal to s
    rng = np.random.default_rng(seed)
    reach = np.flatnonzero(np.isfinite(V))
    for s in rng.choice(reach, size=min(5, len(reach)), replace=False):
        path = P.dijkstra(world, world.cell(s), goal, cell_cost=cost)
        assert path.cost == pytest.approx(V[s], abs=1e-9)
    forward = P.dijkstra_distances(world, goal, cell_cost=cost)
    assert not np.allclose(forward[reach], V[reach])  # costs are asymmetric, so this must differ


def _simple_path_costs(world, s, t, step):
    """Costs of every simple path s -> t, by exhaustive depth-first enumeration."""
    table = world.neighbor_table.tolist()
    costs = []

    def dfs(u, visited, acc):
        if u == t:
            costs.append(acc)
            return
        for v in table[u]:
            if v >= 0 and not visited >> v & 1:
                dfs(v, visited | 1 << v, acc + step[v])

    dfs(s, 1 << s, 0.0)
    return np.array(costs)


@pytest.mark.parametrize("seed", range(4))
def test_brute_force_optimality_on_tiny_world(seed):
    rng = np.random.default_rng(seed)
    world = HexWorld(rng.random((3, 3, 2)) < 0.15)
    free = np.flatnonzero(~world.occupancy.ravel())
    s, t = int(free[0]), int(free[-1])
    cost = rng.uniform(0.0, 2.0, world.n_cells)
    costs = _simple_path_costs(world, s, t, (1.0 + cost).tolist())
    assert len(costs) > 10  # the enumeration really explored alternatives
    best = costs.min()
    start, goal = world.cell(s), world.cell(t)
    for plan in (P.dijkstra, P.astar, P.dp_path, P.mip_plan):
        assert plan(world, start, goal, cell_cost=cost).cost == pytest.approx(best, abs=1e-12)
    unit = _simple_path_costs(world, s, t, [1.0] * world.n_cells).min()
    assert P.bfs(world, start, goal).cost == unit


def test_clearance_cost_formula_and_safety_aware_astar():
    np.testing.assert_allclose(
        P.clearance_cost(np.array([0.0, 1.0, 2.0, 3.0, np.inf]), d_safe=2.0, weight=4.0),
        [4.0, 2.0, 0.0, 0.0, 0.0],
    )
    with pytest.raises(InvalidInputError):
        P.clearance_cost(np.array([np.nan]))
    world, start, goal = scenario((8, 8, 2), "dense", 3)
    # clearance by brute force: grid distance to the nearest obstacle cell
    cells, obstacles = world.all_cells(), np.argwhere(world.occupancy)
    clear = world.layout.distance(cells[:, None, :], obstacles[None, :, :]).min(axis=1)
    penalty = P.clearance_cost(clear, d_safe=3.0, weight=5.0)
    unit = P.astar(world, start, goal)
    safe = P.astar(world, start, goal, cell_cost=penalty)
    # optimal for moves + penalty and never fewer moves than the shortest path => less penalty
    pen = lambda p: penalty[world.index(p.cells[1:])].sum()  # noqa: E731
    assert pen(safe) <= pen(unit) + 1e-9
    assert safe.n_steps >= unit.n_steps


def test_plan_dispatches_by_name():
    world, start, goal = scenario((6, 6, 3), "medium", 2)
    assert P.plan(world, start, goal).planner == "astar"
    for name in P.PLANNER_NAMES:
        kwargs = {"rng": 0, "max_iter": 300} if name == "rrt_star" else {}
        path = P.plan(world, start, goal, name, **kwargs)
        np.testing.assert_allclose(path.points[[0, -1]], world.layout.cell_to_point([start, goal]))
    with pytest.raises(InvalidInputError, match="unknown planner"):
        P.plan(world, start, goal, "prm")


def test_start_equals_goal_gives_single_cell():
    world, start, _ = scenario((6, 6, 3), "simple", 0)
    for plan in (P.bfs, P.dijkstra, P.astar, P.greedy_best_first, P.dp_path, P.mip_plan):
        path = plan(world, start, start)
        assert path.n_steps == 0 and path.cost == 0.0
    assert P.rrt_star(world, start, start, rng=0).n_steps == 0


# --- errors -------------------------------------------------------------------------------------


def _walled_world():
    """A goal cell whose 8 neighbours are all obstacles."""
    layout = HexLayout()
    goal = np.array([3, 3, 1])
    walls = layout.neighbors(goal)
    walls = walls[(walls >= 0).all(axis=1) & (walls < [7, 7, 3]).all(axis=1)]
    return HexWorld.from_obstacles((7, 7, 3), walls, layout), np.array([0, 0, 0]), goal


ALL_PLANNERS = [
    P.bfs,
    P.dijkstra,
    P.astar,
    P.greedy_best_first,
    P.dp_path,
    P.mip_plan,
    lambda w, s, g: P.rrt_star(w, s, g, rng=0, max_iter=200),
]


@pytest.mark.parametrize("plan", ALL_PLANNERS)
def test_unreachable_goal_raises_no_path_naming_ends(plan):
    world, start, goal = _walled_world()
    with pytest.raises(NoPathError, match=r"\[0, 0, 0\].*\[3, 3, 1\]"):
        plan(world, start, goal)


@pytest.mark.parametrize("plan", ALL_PLANNERS)
def test_blocked_or_outside_endpoints_raise_invalid_input(plan):
    world, start, goal = _walled_world()
    blocked = np.argwhere(world.occupancy)[0]
    with pytest.raises(InvalidInputError, match="start.*obstacle"):
        plan(world, blocked, goal)
    with pytest.raises(InvalidInputError, match="goal.*obstacle"):
        plan(world, start, blocked)
    with pytest.raises(InvalidInputError, match="outside the grid"):
        plan(world, np.array([7, 0, 0]), goal)
    with pytest.raises(InvalidInputError, match="goal.*outside"):
        plan(world, start, np.array([0, 0, -1]))


def test_bad_cell_cost_raises():
    world, start, goal = _walled_world()
    with pytest.raises(InvalidInputError, match="cell_cost"):
        P.dijkstra(world, start, [1, 1, 1], cell_cost=np.ones(5))
    with pytest.raises(InvalidInputError, match="cell_cost"):
        P.astar(world, start, [1, 1, 1], cell_cost=-np.ones(world.n_cells))
    with pytest.raises(InvalidInputError, match="goal"):
        P.value_iteration(world, np.argwhere(world.occupancy)[0])


def test_path_dataclass():
    pts = np.array([[0.0, 0, 0], [3, 4, 0], [3, 4, 10]])
    path = P.Path(np.zeros((3, 3)), pts, 2.0, "x")
    assert path.length == pytest.approx(15.0)
    assert path.n_steps == 2 and path.cells.dtype == np.int64
    with pytest.raises(ValueError):
        path.points[0, 0] = 1.0  # read-only
    with pytest.raises(InvalidInputError):
        P.Path(np.zeros((2, 3)), pts, 0.0, "x")
    with pytest.raises(InvalidInputError, match="not a move"):
        P.path_cost(HexWorld.empty((4, 4, 2)), np.array([[0, 0, 0], [2, 0, 0]]))


# --- continuous: collision checks, RRT*, smoothing ---------------------------------------------


@pytest.mark.parametrize("layout", [None, AXIAL, SMALL])
def test_exact_segment_check_matches_dense_sampling(layout):
    world, _, _ = scenario((6, 6, 3), "dense", 1, layout)
    size = world.layout.size
    rng = np.random.default_rng(0)
    low, high = world.bounds
    a = rng.uniform(low, high, (500, 3))
    b = a + rng.normal(0.0, 1.2 * size, (500, 3))
    exact = P.segments_free(world, a, b)
    dense = P.segments_free(world, a, b, max_step=0.002 * size)
    assert 0.1 < exact.mean() < 0.9  # both outcomes occur
    assert not (exact & ~dense).any()  # never calls a colliding segment free
    assert (exact == dense).mean() > 0.995


def test_exact_check_catches_corner_cut_that_coarse_sampling_misses():
    layout = HexLayout()
    blocked = np.array([2, 2, 1])
    world = HexWorld.from_obstacles((5, 5, 3), blocked[None], layout)
    cx, cy, cz = layout.cell_to_point(blocked)
    x = cx + layout.size - 0.05  # 0.17 m chord through the obstacle near its corner at +x
    p0, p1 = np.array([x, cy - 3.2, cz]), np.array([x, cy + 2.8, cz])
    assert world.points_free(np.stack([p0, p1])).all()
    assert P.segment_free(world, p0, p1, max_step=0.1 * layout.size)  # 0.5 m samples miss it
    assert not P.segment_free(world, p0, p1)
    assert not P.segment_free(world, p0, p1, max_step=0.01)


def test_segment_along_a_shared_edge_touches_both_cells():
    layout = HexLayout()
    a = np.array([1, 2, 0])
    cube = layout.to_cube(a)
    side1, side2 = layout.from_cube(cube + [1, 0, -1], 0), layout.from_cube(cube + [1, -1, 0], 0)
    far = layout.from_cube(cube + [2, -1, -1], 0)  # two moves away, straight through their edge
    p0, p1 = layout.cell_to_point(a), layout.cell_to_point(far)
    assert P.segment_free(HexWorld.empty((6, 6, 2), layout), p0, p1)
    for blocked in (side1, side2):
        world = HexWorld.from_obstacles((6, 6, 2), blocked[None], layout)
        assert not P.segment_free(world, p0, p1)
        assert not P.segment_free(world, p1, p0)


RRT_CASES = [((6, 6, 3), "dense", 0), ((7, 5, 4), "medium", 1), ((8, 8, 2), 0.2, 2)]
RRT_ITER = 400


@functools.cache
def rrt_case(shape, density, seed):
    world, start, goal = scenario(shape, density, seed)
    return world, start, goal, P.rrt_star(world, start, goal, rng=seed, max_iter=RRT_ITER)


@pytest.mark.parametrize("shape,density,seed", RRT_CASES)
def test_rrt_star_collision_free_and_consistent(shape, density, seed):
    world, start, goal, path = rrt_case(shape, density, seed)
    np.testing.assert_allclose(path.points[0], world.layout.cell_to_point(start))
    np.testing.assert_allclose(path.points[-1], world.layout.cell_to_point(goal))
    assert P.path_free(world, path.points)
    assert P.path_free(world, path.points, max_step=DENSE_STEP)
    np.testing.assert_array_equal(path.cells, world.layout.point_to_cell(path.points))
    # the tree's cost bookkeeping (including subtree updates after rewiring) matches the geometry
    assert path.cost == pytest.approx(path.length, rel=1e-9)
    straight = np.linalg.norm(path.points[-1] - path.points[0])
    assert path.length >= straight - 1e-9


@pytest.mark.parametrize("shape,density,seed", RRT_CASES[1:2])
def test_rrt_star_tree_costs_are_consistent_after_rewiring(shape, density, seed):
    world, start, goal, path = rrt_case(shape, density, seed)
    tree = P.rrt_star_tree(world, start, goal, rng=seed, max_iter=RRT_ITER)
    child = np.flatnonzero(tree.parent >= 0)
    assert len(child) == len(tree.points) - 1 and tree.parent[0] == -1
    edge = np.linalg.norm(tree.points[child] - tree.points[tree.parent[child]], axis=1)
    # cost = parent's cost + edge for every node: fails if a rewire leaves a subtree stale
    np.testing.assert_allclose(tree.cost[child], tree.cost[tree.parent[child]] + edge, atol=1e-9)
    assert P.segments_free(world, tree.points[child], tree.points[tree.parent[child]]).all()
    # the same seed grows the same tree, whose best goal branch is the planned path
    total = tree.cost[tree.goal_links] + np.linalg.norm(
        tree.points[tree.goal_links] - tree.goal, axis=1
    )
    best = np.vstack([tree.branch(tree.goal_links[np.argmin(total)]), tree.goal])
    repeated = np.concatenate([[False], (np.diff(best, axis=0) == 0).all(axis=1)])
    np.testing.assert_array_equal(best[~repeated], path.points)  # (the goal node may repeat)


def test_rrt_star_stays_in_plane_of_one_level_world():
    world, start, goal = scenario((7, 7, 1), "medium", 3)
    path = P.rrt_star(world, start, goal, rng=3, max_iter=300)
    assert np.all(path.points[:, 2] == 0.0) and P.path_free(world, path.points)


def test_rrt_star_nearly_straight_in_empty_world():
    world = HexWorld.empty((6, 6, 2))
    start, goal = np.array([0, 0, 0]), np.array([5, 5, 1])
    path = P.rrt_star(world, start, goal, rng=0, max_iter=300)
    straight = np.linalg.norm(path.points[-1] - path.points[0])
    assert path.length <= 1.05 * straight


# the last three: without the fallback to the polyline, the curve enters an obstacle there
SMOOTH_CASES = CASES[:6] + [
    ((6, 6, 3), "medium", 4),
    ((7, 5, 4), "medium", 13),
    ((8, 8, 2), "dense", 5),
]


@pytest.mark.parametrize("shape,density,seed", SMOOTH_CASES)
def test_smooth_path_collision_free_same_ends(shape, density, seed):
    world, start, goal = scenario(shape, density, seed)
    grid = P.astar(world, start, goal)
    for kwargs in ({}, {"n_points": 3}, {"rng": seed}, {"n_points": 120}):
        smooth = P.smooth_path(world, grid, **kwargs)
        assert smooth.planner == "astar+smooth"
        np.testing.assert_allclose(smooth.points[0], grid.points[0])
        np.testing.assert_allclose(smooth.points[-1], grid.points[-1])
        assert P.path_free(world, smooth.points)
        assert P.path_free(world, smooth.points, max_step=DENSE_STEP)
        assert smooth.cost == pytest.approx(smooth.length)
        if kwargs.get("n_points") == 120:
            assert len(smooth.points) == 120  # the published cases' smooth-path size
        # a curve through the kept waypoints may be a little longer than their polyline
        assert smooth.length <= 1.05 * grid.length
    kept = P.shortcut(world, grid.points)
    assert np.linalg.norm(np.diff(kept, axis=0), axis=1).sum() <= grid.length + 1e-9
    assert P.path_free(world, kept)


def test_smooth_path_of_rrt_star_and_segment_helpers():
    world, start, goal, path = rrt_case(*RRT_CASES[0])
    smooth = P.smooth_path(world, path, rng=1)
    assert P.path_free(world, smooth.points, max_step=DENSE_STEP)
    np.testing.assert_allclose(smooth.points[[0, -1]], path.points[[0, -1]])
    assert smooth.length <= 1.05 * path.length
    assert smooth.seconds >= path.seconds


def test_corridor_cells_contains_path_and_grows():
    world, start, goal = scenario((8, 8, 2), "medium", 4)
    path = P.astar(world, start, goal)
    sizes = [corridor_cells(world, path.cells, k).sum() for k in range(3)]
    assert sizes[0] == len(path.cells)
    assert sizes[0] < sizes[1] < sizes[2]
    assert corridor_cells(world, path.cells, 2)[world.index(path.cells)].all()
