"""Worlds: Eq. 15–16 obstacle statistics, neighbour tables, solvable scenarios, clear errors."""

import math
from collections import deque

import numpy as np
import pytest

from irltp_lite.errors import InvalidInputError, NoPathError
from irltp_lite.geo.hexgrid import HexLayout
from irltp_lite.geo.world import (
    PRESETS,
    HexWorld,
    bfs_distances,
    expected_obstacle_fraction,
    generate_obstacles,
    make_scenario,
    resolve_density,
    sample_start_goal,
)


@pytest.mark.parametrize("density", ["simple", "medium", "dense", 0.3])
def test_obstacle_fraction_matches_eq15_16_within_sampling_error(density):
    shape = (10, 10, 5)
    fractions = np.array([generate_obstacles(shape, density, seed).mean() for seed in range(300)])
    expected = expected_obstacle_fraction(shape, density)
    stderr = fractions.std(ddof=1) / math.sqrt(len(fractions))
    assert abs(fractions.mean() - expected) < 4 * stderr + 1e-3


def test_expected_fraction_by_monte_carlo_of_the_formula():
    # An independent simulation of Eq. 15–16, one column at a time, agrees with the closed form.
    rng = np.random.default_rng(0)
    n_c, n_r, n_h, rho = 4, 3, 4, 0.2
    n_obs = math.ceil(rho * n_c * n_r * n_h)
    occupied = []
    for _ in range(3000):
        occ = np.zeros((n_c, n_r, n_h), bool)
        for _ in range(n_obs):
            c, r, h = rng.integers(n_c), rng.integers(n_r), rng.integers(n_h)
            top = rng.integers(h, n_h)
            occ[c, r, h : top + 1] = True
        occupied.append(occ.mean())
    assert expected_obstacle_fraction((n_c, n_r, n_h), rho) == pytest.approx(
        np.mean(occupied), abs=0.005
    )


def test_columns_are_contiguous_and_denser_above_the_ground():
    occ = np.stack([generate_obstacles((10, 10, 5), "dense", s) for s in range(200)])
    # Eq. 15-16: P(a column covers level z) grows from the ground up (it dips at the very top)
    per_level = occ.mean(axis=(0, 1, 2))
    assert per_level[0] < per_level[1] < per_level[2]
    assert per_level[-1] > 1.5 * per_level[0]  # more obstacles at upper levels (docs/dataset.md)
    single = generate_obstacles((1, 1, 6), 1 / 6, 3)  # one column: a contiguous run of levels
    levels = np.flatnonzero(single[0, 0])
    assert len(levels) >= 1 and np.all(np.diff(levels) == 1)


def test_generator_is_seeded():
    a = generate_obstacles((8, 8, 4), 0.1, 7)
    np.testing.assert_array_equal(a, generate_obstacles((8, 8, 4), 0.1, 7))
    assert not np.array_equal(a, generate_obstacles((8, 8, 4), 0.1, 8))


def _bfs_reference(world, start):
    """Plain BFS over the layout's neighbours, as a reference for the vectorised one."""
    dist = {tuple(start): 0}
    queue = deque([tuple(start)])
    while queue:
        cell = queue.popleft()
        for nbr in world.layout.neighbors(np.array(cell)):
            key = tuple(int(v) for v in nbr)
            if key not in dist and world.is_free(nbr):
                dist[key] = dist[cell] + 1
                queue.append(key)
    return dist


@pytest.mark.parametrize("offset", ["odd-q", "axial"])
def test_bfs_distances_match_reference(offset):
    scenario = make_scenario((6, 5, 3), 0.15, 3, layout=HexLayout(offset=offset))
    world = scenario.world
    ref = _bfs_reference(world, scenario.start)
    got = bfs_distances(world, scenario.start)
    expected = np.full(world.n_cells, -1)
    for cell, d in ref.items():
        expected[world.index(np.array(cell))] = d
    np.testing.assert_array_equal(got, expected)


def test_neighbor_table_masks_obstacles_and_borders():
    world = HexWorld.from_obstacles((3, 3, 2), [[1, 1, 0]])
    table = world.neighbor_table
    assert table.shape == (18, 8)
    blocked = world.index(np.array([1, 1, 0]))
    assert np.all(table[blocked] == -1)
    assert not np.any(table == blocked)
    corner = world.index(np.array([0, 0, 0]))
    assert table[corner, 7] == -1  # no level below 0
    assert table[corner, 6] == world.index(np.array([0, 0, 1]))
    valid = table[table >= 0]
    assert np.all(world.is_free(world.cell(valid)))


@pytest.mark.parametrize("density", list(PRESETS))
def test_every_sampled_scenario_is_solvable(density):
    for seed in range(25):
        sc = make_scenario((10, 10, 5), density, seed)
        assert sc.world.is_free(sc.start) and sc.world.is_free(sc.goal)
        assert bfs_distances(sc.world, sc.start)[sc.world.index(sc.goal)] > 0


def test_scenarios_repeat_for_a_seed():
    a, b = make_scenario(seed=11), make_scenario(seed=11)
    np.testing.assert_array_equal(a.world.occupancy, b.world.occupancy)
    np.testing.assert_array_equal(a.start, b.start)
    np.testing.assert_array_equal(a.goal, b.goal)


def test_unsolvable_world_gives_clear_error():
    occ = np.ones((4, 4, 2), bool)
    occ[0, 0, 0] = occ[3, 3, 1] = False  # two isolated free cells
    with pytest.raises(NoPathError, match="after 5 attempts"):
        sample_start_goal(HexWorld(occ), 0, min_distance=1, max_attempts=5)
    with pytest.raises(NoPathError):
        make_scenario((1, 1, 1), 0.0, 0, max_attempts=3)  # one cell: no pair exists


def test_points_free_and_bounds():
    world = HexWorld.from_obstacles((4, 4, 3), [[2, 2, 1]])
    centres = world.layout.cell_to_point(world.all_cells())
    np.testing.assert_array_equal(world.points_free(centres), ~world.occupancy.reshape(-1))
    low, high = world.bounds
    assert np.all(centres >= low) and np.all(centres <= high)
    assert not world.points_free(np.array([[-20.0, 0, 0], [0, 0, 31.0]])).any()


def test_bad_inputs_are_named():
    with pytest.raises(InvalidInputError, match="preset"):
        resolve_density("crowded")
    with pytest.raises(InvalidInputError, match="density"):
        resolve_density(1.5)
    with pytest.raises(InvalidInputError, match="shape"):
        generate_obstacles((0, 3, 3), 0.1, 0)
    with pytest.raises(InvalidInputError, match="outside grid"):
        HexWorld.from_obstacles((3, 3, 3), [[3, 0, 0]])
