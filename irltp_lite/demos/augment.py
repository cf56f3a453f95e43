"""Data augmentation of expert demonstrations (IRL-TP paper, §4): reversing the scenario
direction and rotating (or mirroring) the navigation space by hex symmetries.

A 60° rotation of a rectangular odd-q grid does not fit the rectangle, so the transformed
navigation space is placed in an *enlarged* grid: its bounding box in the same offset
convention, translated (a cube translation, itself an isometry) to start at (0, 0). Cells of the
new grid that are not images of navigation cells are ``padding``: blocked in ``occupancy`` and
flagged in ``Demonstration.padding``, so nothing is lost or invented and the transform can be
undone exactly (six rotations by 60° give back the original). Every augmented demonstration
is *re-flown* by the expert's controller in its new world, so its actions are genuine actions
in [-1, 1]³ (a rotated action vector would leave the cube) and its flight is collision-checked.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from irltp_lite.demos.experts import Demonstration, ExpertConfig, fly_demonstration
from irltp_lite.errors import InvalidInputError
from irltp_lite.geo.hexgrid import SQRT3, cube_reflect, cube_rotate
from irltp_lite.geo.uav import UAVParams
from irltp_lite.geo.world import HexWorld


def reverse(
    demo: Demonstration, *, params: UAVParams = UAVParams(), config: ExpertConfig = ExpertConfig()
) -> Demonstration:
    """The same scenario flown the other way: start and goal swapped, path and waypoints
    reversed, and flown back by the controller."""
    world = demo.world
    tag = "" if demo.augmentation == "reverse" else "reverse"
    if demo.augmentation not in ("", "reverse"):
        tag = demo.augmentation + "+reverse"
    return fly_demonstration(
        world,
        demo.cells[::-1],
        demo.waypoints[::-1],
        start=demo.goal,
        goal=demo.start,
        seed=demo.seed,
        params=params,
        config=config,
        cruise_speed=demo.cruise_speed,
        padding=demo.padding,
        augmentation=tag,
        disturbance=demo.disturbance,
    )


def rotate(
    demo: Demonstration,
    k: int,
    *,
    params: UAVParams = UAVParams(),
    config: ExpertConfig = ExpertConfig(),
) -> Demonstration:
    """Rotate the navigation space by ``k`` × 60° counter-clockwise about the vertical axis
    through the grid's central cell (into an enlarged grid, see the module docstring)."""
    k = int(k) % 6
    return _transform(demo, lambda cube: cube_rotate(cube, k), f"rot{k}", params, config)


def reflect(
    demo: Demonstration,
    axis: str = "q",
    *,
    params: UAVParams = UAVParams(),
    config: ExpertConfig = ExpertConfig(),
) -> Demonstration:
    """Mirror the navigation space across the cube ``axis`` (``"q"``, ``"r"`` or ``"s"``)
    through the grid's central cell (into an enlarged grid, see the module docstring)."""
    if axis not in ("q", "r", "s"):
        raise InvalidInputError(f"reflection axis must be 'q', 'r' or 's', got {axis!r}")
    return _transform(
        demo, lambda cube: cube_reflect(cube, axis), f"reflect_{axis}", params, config
    )


def random_augmentations(
    demo: Demonstration,
    rng: np.random.Generator | int | None,
    *,
    params: UAVParams = UAVParams(),
    config: ExpertConfig = ExpertConfig(),
) -> list[Demonstration]:
    """The paper's two augmentations of one demonstration: its reversal and a random rotation
    (k uniform in 1..5)."""
    rng = np.random.default_rng(rng)
    k = int(rng.integers(1, 6))
    return [
        reverse(demo, params=params, config=config),
        rotate(demo, k, params=params, config=config),
    ]


def _planar_matrix(cube_map: Callable[[np.ndarray], np.ndarray], size: float) -> np.ndarray:
    """The 2×2 map on planar metres ``(x, y)`` induced by a linear map on cube coordinates."""
    # cube (q, r) -> metres: x = 1.5 size q, y = sqrt(3) size (r + q / 2)
    to_xy = np.array([[1.5 * size, 0.0], [0.5 * SQRT3 * size, SQRT3 * size]])
    images = cube_map(np.array([[1, 0, -1], [0, 1, -1]]))[:, :2].T.astype(np.float64)
    return to_xy @ images @ np.linalg.inv(to_xy)


def _transform(
    demo: Demonstration,
    cube_map: Callable[[np.ndarray], np.ndarray],
    tag: str,
    params: UAVParams,
    config: ExpertConfig,
) -> Demonstration:
    """Apply a hex symmetry about the central cell, re-grid, and re-fly."""
    lay = demo.layout
    shape = np.asarray(demo.occupancy.shape)
    centre = lay.to_cube(np.array([shape[0] // 2, shape[1] // 2, 0]))
    nav = np.argwhere(~demo.padding)  # navigation cells (col, row, level)

    def image(cells: np.ndarray) -> np.ndarray:
        """Cube coordinates of the transformed cells, before the shift."""
        return cube_map(lay.to_cube(cells) - centre) + centre

    moved = lay.from_cube(image(nav), nav[:, 2])
    # Any cube translation is an isometry of the tiling; col = q in both storages, and a row
    # shift at fixed q moves r only, so these two shifts put the bounding box at (0, 0).
    dq = -int(moved[:, 0].min())
    shift = np.array([dq, 0, -dq])
    min_row = int(lay.from_cube(image(nav) + shift, nav[:, 2])[:, 1].min())
    shift = shift + np.array([0, -min_row, min_row])

    def cell_map(cells: np.ndarray) -> np.ndarray:
        cells = np.asarray(cells, dtype=np.int64)
        return lay.from_cube(image(cells) + shift, cells[..., 2])

    new_nav = cell_map(nav)
    new_shape = tuple(int(v) for v in new_nav.max(axis=0) + 1)
    padding = np.ones(new_shape, dtype=bool)
    padding[tuple(new_nav.T)] = False
    occupancy = padding.copy()
    occupancy[tuple(new_nav.T)] = demo.occupancy[tuple(nav.T)]

    matrix = _planar_matrix(cube_map, lay.size)
    origin = lay.cell_to_point(np.array([shape[0] // 2, shape[1] // 2, 0]))[:2]
    offset_xy = lay.cell_to_point(cell_map(np.array([shape[0] // 2, shape[1] // 2, 0])))[:2]
    waypoints = demo.waypoints.copy()
    waypoints[:, :2] = (waypoints[:, :2] - origin) @ matrix.T + offset_xy

    world = HexWorld(occupancy, lay)
    prev = demo.augmentation
    return fly_demonstration(
        world,
        cell_map(demo.cells),
        waypoints,
        start=cell_map(demo.start),
        goal=cell_map(demo.goal),
        seed=demo.seed,
        params=params,
        config=config,
        cruise_speed=demo.cruise_speed,
        padding=padding,
        augmentation=tag if not prev else f"{prev}+{tag}",
        disturbance=demo.disturbance,
    )
