"""Hex math: literal vectors, round trips, properties, and Hex(p) against brute force."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from irltp_lite.errors import InvalidInputError
from irltp_lite.geo.hexgrid import (
    CUBE_DIRECTIONS,
    HexLayout,
    cube_distance,
    cube_line,
    cube_neighbor,
    cube_reflect,
    cube_ring,
    cube_rotate,
    cube_round,
    cube_spiral,
    cube_to_oddq,
    oddq_to_cube,
)

coord = st.integers(-50, 50)
cubes = st.tuples(coord, coord).map(lambda qr: np.array([qr[0], qr[1], -qr[0] - qr[1]]))


def test_literal_vectors():
    # Red Blob Games: the neighbour of Hex(1,-2,1) in direction 2 is Hex(1,-3,2).
    np.testing.assert_array_equal(cube_neighbor([1, -2, 1], 2), [1, -3, 2])
    assert cube_distance(np.array([3, -7, 4]), np.array([0, 0, 0])) == 7
    np.testing.assert_array_equal(cube_rotate([1, -3, 2], 1), [3, -2, -1])
    np.testing.assert_array_equal(cube_reflect([1, -3, 2], "q"), [1, 2, -3])


def test_cube_round_at_half_boundaries():
    # Rounding cases from the Red Blob guide: 0.499 stays, 0.501 goes to the next hex.
    a, b = np.array([0.0, 0.0, 0.0]), np.array([1.0, -1.0, 0.0])
    np.testing.assert_array_equal(cube_round(a * 0.501 + b * 0.499), [0, 0, 0])
    np.testing.assert_array_equal(cube_round(a * 0.499 + b * 0.501), [1, -1, 0])


@given(cubes)
def test_cube_invariants(c):
    assert c.sum() == 0
    nbrs = np.asarray(cube_neighbor(c, 0))[None] + CUBE_DIRECTIONS - CUBE_DIRECTIONS[0]
    assert np.all(nbrs.sum(axis=1) == 0)
    assert np.all(cube_distance(nbrs, c) == 1)
    np.testing.assert_array_equal(cube_rotate(c, 6), c)
    np.testing.assert_array_equal(cube_reflect(cube_reflect(c, "r"), "r"), c)
    # 60° rotation preserves distance to the origin
    assert cube_distance(cube_rotate(c, 1), np.zeros(3)) == cube_distance(c, np.zeros(3))


@given(cubes, cubes, cubes)
def test_distance_is_a_metric(a, b, c):
    d = cube_distance
    assert d(a, b) == d(b, a)
    assert (d(a, b) == 0) == np.array_equal(a, b)
    assert d(a, c) <= d(a, b) + d(b, c)


@given(st.integers(0, 7), cubes)
def test_ring_and_spiral(radius, center):
    ring = cube_ring(center, radius)
    assert len(ring) == max(1, 6 * radius)
    assert np.all(cube_distance(ring, center) == radius)
    assert len(np.unique(ring, axis=0)) == len(ring)
    assert len(cube_spiral(center, radius)) == 1 + 3 * radius * (radius + 1)


@given(cubes, cubes)
def test_line_is_connected(a, b):
    line = cube_line(a, b)
    assert len(line) == cube_distance(a, b) + 1
    np.testing.assert_array_equal(line[0], a)
    np.testing.assert_array_equal(line[-1], b)
    assert np.all(cube_distance(line[1:], line[:-1]) == 1)


@given(st.integers(-40, 40), st.integers(-40, 40))
def test_oddq_round_trip(col, row):
    cube = oddq_to_cube(col, row)
    assert cube.sum() == 0
    assert cube_to_oddq(cube) == (col, row)


@pytest.mark.parametrize("offset", ["odd-q", "axial"])
def test_cell_point_round_trip(offset):
    layout = HexLayout(offset=offset)
    cells = np.stack(np.meshgrid(np.arange(-3, 8), np.arange(-2, 6), np.arange(4)), -1).reshape(
        -1, 3
    )
    np.testing.assert_array_equal(layout.point_to_cell(layout.cell_to_point(cells)), cells)


def test_dataset_geometry_of_centres():
    # docs/dataset.md: x = 1.5*5*col, y = sqrt(3)*5*(row + 0.5*(col & 1)), z = 10*level.
    layout = HexLayout(size=5.0, h_step=10.0, offset="odd-q")
    cells = np.array([[3, 2, 1], [0, 5, 0], [4, 1, 3]])
    expected = np.stack(
        [
            7.5 * cells[:, 0],
            np.sqrt(3) * 5 * (cells[:, 1] + 0.5 * (cells[:, 0] & 1)),
            10.0 * cells[:, 2],
        ],
        axis=1,
    )
    np.testing.assert_allclose(layout.cell_to_point(cells), expected)
    np.testing.assert_allclose(layout.cell_to_point(cells[0]), expected[0])  # (3,) accepted


@pytest.mark.parametrize("offset", ["odd-q", "axial"])
def test_point_to_cell_equals_brute_force_nearest_centre(offset, rng):
    layout = HexLayout(size=5.0, h_step=10.0, offset=offset)
    cells = np.stack(np.meshgrid(np.arange(-2, 14), np.arange(-12, 14), [0]), -1).reshape(-1, 3)
    centres = layout.cell_to_point(cells)[:, :2]
    points = np.column_stack(
        [rng.uniform(0, 80, 4000), rng.uniform(0, 80, 4000), rng.uniform(-4.9, 34.9, 4000)]
    )
    nearest = cells[np.argmin(((points[:, None, :2] - centres[None]) ** 2).sum(-1), axis=1)]
    got = layout.point_to_cell(points)
    np.testing.assert_array_equal(got[:, :2], nearest[:, :2])
    np.testing.assert_array_equal(got[:, 2], np.floor(points[:, 2] / 10.0 + 0.5))


def test_neighbours_are_adjacent_in_both_layouts():
    for offset in ("odd-q", "axial"):
        layout = HexLayout(offset=offset)
        cells = np.array([[2, 3, 1], [3, 3, 1], [0, 0, 0]])
        nbrs = layout.neighbors(cells)
        assert nbrs.shape == (3, 8, 3)
        assert np.all(layout.distance(nbrs, cells[:, None, :]) == 1)
        gaps = np.linalg.norm(
            layout.cell_to_point(nbrs[:, :6].reshape(-1, 3))
            - np.repeat(layout.cell_to_point(cells), 6, axis=0),
            axis=1,
        )
        np.testing.assert_allclose(gaps, np.sqrt(3) * 5.0)
        np.testing.assert_array_equal(nbrs[:, 6], cells + [0, 0, 1])
        np.testing.assert_array_equal(nbrs[:, 7], cells - [0, 0, 1])


def test_odd_q_neighbours_literal():
    # odd-q, flat-top: an even column's upper-right neighbour is one row up, an odd column's not.
    layout = HexLayout(offset="odd-q")
    even = {tuple(c) for c in layout.neighbors([2, 2, 0])[:6]}
    odd = {tuple(c) for c in layout.neighbors([3, 2, 0])[:6]}
    assert even == {(3, 2, 0), (3, 1, 0), (2, 1, 0), (1, 1, 0), (1, 2, 0), (2, 3, 0)}
    assert odd == {(4, 3, 0), (4, 2, 0), (3, 1, 0), (2, 2, 0), (2, 3, 0), (3, 3, 0)}


@pytest.mark.parametrize("offset", ["odd-q", "axial"])
def test_rotations_and_reflections_preserve_distance(offset, rng):
    layout = HexLayout(offset=offset)
    cells = rng.integers(0, 10, (50, 3))
    center = np.array([5, 5, 0])
    for k in range(6):
        rot = layout.rotate(cells, k, center)
        planar = cube_distance(layout.to_cube(rot), layout.to_cube(center))
        np.testing.assert_array_equal(
            planar, cube_distance(layout.to_cube(cells), layout.to_cube(center))
        )
        np.testing.assert_array_equal(rot[:, 2], cells[:, 2])
    back = cells
    for _ in range(6):
        back = layout.rotate(back, 1, center)
    np.testing.assert_array_equal(back, cells)
    d0 = layout.distance(cells[:, None], cells[None])
    for rot in (layout.rotate(cells, 2, center), layout.reflect(cells, "s", center)):
        np.testing.assert_array_equal(layout.distance(rot[:, None], rot[None]), d0)


def test_corners_lie_on_circumradius():
    layout = HexLayout(size=5.0)
    corners = layout.corners([[1, 1, 0], [2, 0, 0]])
    centres = layout.cell_to_point([[1, 1, 0], [2, 0, 0]])[:, None, :2]
    np.testing.assert_allclose(np.linalg.norm(corners - centres, axis=-1), 5.0)
    assert layout.hex_area == pytest.approx(1.5 * np.sqrt(3) * 25)


def test_bad_layout_and_shapes():
    with pytest.raises(InvalidInputError, match="offset"):
        HexLayout(offset="even-r")
    with pytest.raises(InvalidInputError, match="size"):
        HexLayout(size=-1)
    with pytest.raises(InvalidInputError, match="shape"):
        HexLayout().point_to_cell(np.zeros((4, 2)))
