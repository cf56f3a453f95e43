"""Matplotlib figures of hex worlds: per-level maps, the "potential map", learning curves, metric bars.

Colours follow the IRL-TP paper (Fig. 2: "red blocks are high-risk zones and light blue blocks are
potential zones"; expert trajectories drawn as lines). Each level is one vectorised
`PolyCollection` built from `HexLayout.corners`, never one patch per cell. Every function takes
``ax=None`` (a new figure through pyplot, so notebooks show it) and returns the Axes it drew on,
or the Figure for multi-panel plots. Works under the Agg backend.

It stays whole: every figure shares the palette, the per-level hex collection and the ``ax=None``
convention.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import PolyCollection
from matplotlib.colors import Normalize, to_rgba
from matplotlib.figure import Figure

from irltp_lite.errors import InvalidInputError
from irltp_lite.geo.world import HexWorld

COLORS: dict[str, str] = {
    "obstacle": "#d7301f",  # red: high-risk zones (paper, Fig. 2)
    "free": "#a6d8f0",  # light blue: potential zones
    "path": "#ffd23f",  # amber: cells of the expert / planned path
    "trajectory": "#08306b",  # dark blue: flown trajectories
    "start": "#2ca02c",
    "goal": "#ffbf00",
    "edge": "#ffffff",
}
HEX_GID = "hex-cells"  # gid of the per-level PolyCollection (tests and users can find it)
POTENTIAL_GID = "potential"
OBSTACLE_OVERLAY_GID = "obstacle-overlay"
WHOLE_TRAJECTORY_GID = "trajectory-whole"


# --- small helpers ---------------------------------------------------------------------------


def _axes(ax: Axes | None, figsize: tuple[float, float] = (5.0, 4.5)) -> Axes:
    if ax is not None:
        return ax
    _, ax = plt.subplots(figsize=figsize)
    return ax


def _check_level(world: HexWorld, level: int) -> int:
    if int(level) != level or not 0 <= level < world.shape[2]:
        raise InvalidInputError(f"level must be an integer in [0, {world.shape[2]}), got {level}")
    return int(level)


def level_cells(world: HexWorld, level: int) -> np.ndarray:
    """Cells ``(cols * rows, 3)`` of one level, in C order over ``(col, row)``."""
    cols, rows = np.meshgrid(np.arange(world.shape[0]), np.arange(world.shape[1]), indexing="ij")
    return np.stack([cols.ravel(), rows.ravel(), np.full(cols.size, level)], axis=1)


def _as_cells(path: Any) -> np.ndarray:
    """Cells ``(K, 3)`` of a path object (anything with ``.cells``) or an array of cells."""
    cells = np.asarray(getattr(path, "cells", path))
    if cells.size == 0:
        return np.zeros((0, 3), dtype=np.int64)
    if cells.ndim != 2 or cells.shape[1] != 3:
        raise InvalidInputError(f"path cells must have shape (K, 3), got {cells.shape}")
    return cells.astype(np.int64)


def _as_points(trajectory: Any, world: HexWorld) -> np.ndarray:
    """Points ``(T, 3)`` in metres of a trajectory (array, or an object with ``.points``)."""
    points = getattr(trajectory, "points", trajectory)
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise InvalidInputError(f"a trajectory must be (T, 3) points in metres, got {points.shape}")
    return points


def _on_level(points: np.ndarray, world: HexWorld, level: int) -> np.ndarray:
    """``(T, 2)`` xy with NaN where the point lies on another level (so the line breaks there)."""
    levels = world.layout.point_to_cell(points)[:, 2]
    xy = points[:, :2].copy()
    xy[levels != level] = np.nan
    return xy


LABELLED_COLORS = ("#08306b", "#ff7f00", "#6a3d9a", "#1b9e77")
"""Line colours of labelled trajectories: the paper's dark blue first, then orange, purple,
teal (none of them the obstacle red, the free-cell blue or the path amber)."""


def _draw_overlays(
    ax: Axes,
    world: HexWorld,
    level: int,
    trajectories: Iterable[Any],
    start: np.ndarray | None,
    goal: np.ndarray | None,
    labels: Sequence[str] | None = None,
) -> None:
    """Trajectories and start/goal markers (hollow when on another level).

    Each trajectory is drawn whole as a thin dashed line (gid ``WHOLE_TRAJECTORY_GID``), so a
    3D flight is never cut by the level, and its part on this level as a solid line: dark blue,
    or with ``labels`` one colour and legend entry a trajectory (the first stays dark blue).
    """
    for k, trajectory in enumerate(trajectories):
        points = _as_points(trajectory, world)
        color = COLORS["trajectory"] if labels is None else LABELLED_COLORS[k % 4]
        (whole,) = ax.plot(
            points[:, 0],
            points[:, 1],
            color=color,
            lw=1.0,
            ls="--",
            alpha=0.5,
            zorder=3,
            label="flight, other levels" if k == 0 and labels is None else None,
        )
        whole.set_gid(WHOLE_TRAJECTORY_GID)
        xy = _on_level(points, world, level)
        ax.plot(
            xy[:, 0],
            xy[:, 1],
            color=color,
            lw=2.0,
            zorder=4,
            label=("trajectory" if k == 0 else None) if labels is None else labels[k],
        )
    for cell, marker, key in ((start, "o", "start"), (goal, "*", "goal")):
        if cell is None:
            continue
        cell = np.asarray(cell, dtype=np.int64)
        x, y, _ = world.layout.cell_to_point(cell)
        here = int(cell[2]) == level
        ax.scatter(
            [x],
            [y],
            s=160 if marker == "*" else 90,
            marker=marker,
            zorder=5,
            facecolors=COLORS[key] if here else "none",
            edgecolors="black" if here else COLORS[key],
            linewidths=1.2,
            label=key,
        )


def _finish_map(ax: Axes, title: str) -> None:
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)


def _grid(
    n: int, ax: Any, ncols: int | None, figsize: tuple[float, float] | None
) -> tuple[Figure, list[Axes]]:
    """A figure with ``n`` panels (or the first ``n`` of the given axes)."""
    if ax is not None:
        axes = list(np.ravel(ax))
        if len(axes) < n:
            raise InvalidInputError(f"need {n} axes, one per level, got {len(axes)}")
        return axes[0].figure, axes[:n]
    ncols = ncols or min(n, 3)
    nrows = math.ceil(n / ncols)
    figsize = figsize or (4.2 * ncols, 3.8 * nrows)
    fig, grid = plt.subplots(nrows, ncols, figsize=figsize, squeeze=False, layout="constrained")
    flat = list(grid.ravel())
    for extra in flat[n:]:
        extra.set_visible(False)
    return fig, flat[:n]


# --- hex maps --------------------------------------------------------------------------------


def plot_level(
    world: HexWorld,
    level: int,
    *,
    path: Any = None,
    trajectories: Sequence[Any] = (),
    start: np.ndarray | None = None,
    goal: np.ndarray | None = None,
    ax: Axes | None = None,
    title: str | None = None,
    labels: Sequence[str] | None = None,
) -> Axes:
    """Hex map of one level: obstacles red, free cells light blue, path cells amber.

    Args:
        world: the hex world.
        level: altitude level to draw, ``0 <= level < world.shape[2]``.
        path: cells ``(K, 3)`` or an object with ``.cells`` (e.g. a planner's ``Path``); its free
            cells on this level are highlighted.
        trajectories: sequence of ``(T, 3)`` point arrays in metres (or objects with ``.points``);
            the parts on this level are drawn as dark blue lines.
        labels: one legend label a trajectory: each then gets its own colour
            (`LABELLED_COLORS`, the first dark blue) and a legend outside the map.
        start, goal: cells ``(3,)``; filled markers on their own level, hollow elsewhere.
        ax: axes to draw on (a new figure when None).
        title: panel title (default ``"level k (z = … m)"``).

    Returns:
        The Axes. The cells are the `PolyCollection` with gid ``"hex-cells"``, one face per cell in
        C order over ``(col, row)``.
    """
    level = _check_level(world, level)
    ax = _axes(ax)
    cells = level_cells(world, level)
    blocked = world.occupancy[:, :, level].reshape(-1)
    colors = np.where(blocked[:, None], to_rgba(COLORS["obstacle"]), to_rgba(COLORS["free"]))
    if path is not None:
        on = _as_cells(path)
        on = on[(on[:, 2] == level) & world.in_bounds(on)]
        flat = on[:, 0] * world.shape[1] + on[:, 1]
        flat = flat[~blocked[flat]]  # a path through an obstacle stays red: the map shows the clash
        colors[flat] = to_rgba(COLORS["path"])
    cells_coll = PolyCollection(
        world.layout.corners(cells),
        facecolors=colors,
        edgecolors=COLORS["edge"],
        linewidths=0.6,
        zorder=1,
    )
    cells_coll.set_gid(HEX_GID)
    ax.add_collection(cells_coll)
    if labels is not None and len(labels) != len(trajectories):
        raise InvalidInputError(f"{len(labels)} labels for {len(trajectories)} trajectories")
    _draw_overlays(ax, world, level, trajectories, start, goal, labels)
    z = level * world.layout.h_step
    _finish_map(ax, title if title is not None else f"level {level} (z = {z:g} m)")
    if labels is not None:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8)
    return ax


def plot_levels(
    world: HexWorld,
    *,
    path: Any = None,
    trajectories: Sequence[Any] = (),
    start: np.ndarray | None = None,
    goal: np.ndarray | None = None,
    ax: Any = None,
    ncols: int | None = None,
    figsize: tuple[float, float] | None = None,
    labels: Sequence[str] | None = None,
) -> Figure:
    """`plot_level` for every level, in a grid (``ncols`` default ``min(levels, 3)``).

    ``ax`` may be a sequence (or array) of at least ``world.shape[2]`` axes; with ``labels`` (as
    in `plot_level`) one legend for the figure, below the maps. Returns the Figure.
    """
    fig, axes = _grid(world.shape[2], ax, ncols, figsize)
    for level, panel in enumerate(axes):
        plot_level(
            world,
            level,
            path=path,
            trajectories=trajectories,
            start=start,
            goal=goal,
            ax=panel,
            labels=labels,
        )
    if labels is not None:
        handles, names = axes[0].get_legend_handles_labels()
        for panel in axes:
            panel.get_legend().remove()
        fig.legend(handles, names, loc="lower right", ncols=len(names), fontsize=9)
    return fig


def _values_grid(world: HexWorld, values: np.ndarray) -> np.ndarray:
    values = np.asarray(values, dtype=np.float64)
    if values.shape not in ((world.n_cells,), world.shape):
        raise InvalidInputError(
            f"values must have shape ({world.n_cells},) or {world.shape}, got {values.shape}"
        )
    return values.reshape(world.shape)


def _default_norm(
    world: HexWorld, grid: np.ndarray, vmin: float | None, vmax: float | None
) -> Normalize:
    """Colour scale over the finite values of the free cells (obstacle rewards would swamp it)."""
    pool = grid[~world.occupancy]
    pool = pool[np.isfinite(pool)]
    if pool.size == 0:
        pool = grid[np.isfinite(grid)]
    lo = float(vmin) if vmin is not None else float(pool.min()) if pool.size else 0.0
    hi = float(vmax) if vmax is not None else float(pool.max()) if pool.size else 1.0
    if hi <= lo:
        lo, hi = lo - 0.5, hi + 0.5
    return Normalize(lo, hi)


def _potential_panel(
    ax: Axes,
    world: HexWorld,
    grid: np.ndarray,
    level: int,
    norm: Normalize,
    cmap: str,
    mark_obstacles: bool,
) -> PolyCollection:
    cells = level_cells(world, level)
    corners = world.layout.corners(cells)
    colormap = plt.get_cmap(cmap).with_extremes(bad="#bbbbbb")
    heat = PolyCollection(corners, cmap=colormap, norm=norm, edgecolors="face", linewidths=0.3)
    heat.set_array(np.ma.masked_invalid(grid[:, :, level].reshape(-1)))
    heat.set_gid(POTENTIAL_GID)
    ax.add_collection(heat)
    blocked = world.occupancy[:, :, level].reshape(-1)
    if mark_obstacles and blocked.any():
        overlay = PolyCollection(
            corners[blocked],
            facecolors=COLORS["obstacle"],  # opaque: an obstacle never shows a reward colour
            hatch="xx",
            edgecolors="#7f0000",
            linewidths=0.8,
            zorder=2,
        )
        overlay.set_gid(OBSTACLE_OVERLAY_GID)
        ax.add_collection(overlay)
    return heat


def plot_potential_map(
    world: HexWorld,
    values: np.ndarray,
    level: int | None = None,
    *,
    ax: Any = None,
    cmap: str = "viridis",
    vmin: float | None = None,
    vmax: float | None = None,
    mark_obstacles: bool = True,
    trajectories: Sequence[Any] = (),
    start: np.ndarray | None = None,
    goal: np.ndarray | None = None,
    label: str = "reward r(s)",
) -> Axes | Figure:
    """The paper's "potential map": a value per cell (e.g. a learned reward) as a heat map.

    Args:
        world: the hex world.
        values: ``(n_cells,)`` in flat-index order, or ``world.shape``; NaN/inf drawn grey.
        level: one level (returns its Axes), or None for every level on one shared colour scale
            (returns the Figure; ``ax`` may then be a sequence of axes).
        cmap, vmin, vmax: colour map and limits (default: range over the free cells).
        mark_obstacles: cover obstacle cells with opaque hatched red (their values are not shown).
        trajectories, start, goal: overlays as in `plot_level`.
        label: colour-bar label.

    Returns:
        The Axes (one level) or the Figure (all levels). The heat cells are the `PolyCollection`
        with gid ``"potential"``; its ``get_array()`` holds the values of that level.
    """
    grid = _values_grid(world, values)
    norm = _default_norm(world, grid, vmin, vmax)
    if level is not None:
        level = _check_level(world, level)
        ax = _axes(ax, figsize=(5.6, 4.5))
        heat = _potential_panel(ax, world, grid, level, norm, cmap, mark_obstacles)
        _draw_overlays(ax, world, level, trajectories, start, goal)
        _finish_map(ax, f"potential map, level {level}")
        ax.figure.colorbar(heat, ax=ax, label=label)
        return ax
    fig, axes = _grid(world.shape[2], ax, None, None)
    for lev, panel in enumerate(axes):
        heat = _potential_panel(panel, world, grid, lev, norm, cmap, mark_obstacles)
        _draw_overlays(panel, world, lev, trajectories, start, goal)
        _finish_map(panel, f"level {lev}")
    fig.colorbar(heat, ax=axes, label=label)
    return fig


# --- training and evaluation plots -----------------------------------------------------------


def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average along the last axis; the first ``window - 1`` use what exists.

    ``out[..., t] = mean(values[..., max(0, t - window + 1): t + 1])``; same shape as ``values``.
    """
    values = np.asarray(values, dtype=np.float64)
    if window < 1:
        raise InvalidInputError(f"moving-average window must be >= 1, got {window}")
    if window == 1 or values.shape[-1] == 0:
        return values.copy()
    csum = np.cumsum(values, axis=-1)
    out = csum.copy()
    out[..., window:] = csum[..., window:] - csum[..., :-window]
    counts = np.minimum(np.arange(1, values.shape[-1] + 1), window)
    return out / counts


def plot_learning_curves(
    curves: Mapping[str, np.ndarray],
    *,
    x: np.ndarray | None = None,
    window: int = 1,
    band: str | None = "std",
    ax: Axes | None = None,
    xlabel: str = "episode",
    ylabel: str = "return",
    colors: Mapping[str, str] | None = None,
) -> Axes:
    """One line per method: the (moving-averaged) curve, or its mean over seeds with a band.

    Args:
        curves: method -> ``(n_points,)`` or ``(n_seeds, n_points)`` values.
        x: shared x values ``(n_points,)`` (default ``0 … n_points - 1``).
        window: trailing moving-average window applied to each seed's curve first.
        band: for 2D curves, ``"std"`` (mean ± std over seeds), ``"sem"`` (± standard error),
            ``"minmax"``, or None.
        ax, xlabel, ylabel: as usual; colors: optional method -> colour.

    Returns:
        The Axes; the lines carry the method names as labels (legend shown).
    """
    if not curves:
        raise InvalidInputError("plot_learning_curves needs at least one curve")
    if band not in ("std", "sem", "minmax", None):
        raise InvalidInputError(f"band must be 'std', 'sem', 'minmax' or None, got {band!r}")
    ax = _axes(ax, figsize=(6.0, 4.0))
    for name, raw in curves.items():
        values = np.asarray(raw, dtype=np.float64)
        if values.ndim not in (1, 2) or values.shape[-1] == 0:
            raise InvalidInputError(
                f"curve {name!r} must be (n,) or (n_seeds, n), got {values.shape}"
            )
        smooth = moving_average(np.atleast_2d(values), window)
        xs = np.arange(smooth.shape[1]) if x is None else np.asarray(x, dtype=np.float64)
        if xs.shape != (smooth.shape[1],):
            raise InvalidInputError(
                f"x has shape {xs.shape}, curve {name!r} has {smooth.shape[1]} points"
            )
        mean = smooth.mean(axis=0)
        (line,) = ax.plot(xs, mean, label=name, color=(colors or {}).get(name), lw=1.8)
        if values.ndim == 2 and values.shape[0] > 1 and band is not None:
            if band == "minmax":
                lo, hi = smooth.min(axis=0), smooth.max(axis=0)
            else:
                spread = smooth.std(axis=0, ddof=1)
                if band == "sem":
                    spread = spread / np.sqrt(smooth.shape[0])
                lo, hi = mean - spread, mean + spread
            ax.fill_between(xs, lo, hi, color=line.get_color(), alpha=0.2, lw=0)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)  # off the curves
    ax.grid(alpha=0.3)
    return ax


def _metric_value(
    table: Mapping[str, Mapping[str, Any]], method: str, metric: str
) -> tuple[float, float]:
    """``(value, error)`` of one cell; a cell may be a number or a ``(mean, std)`` pair."""
    row = table[method]
    if metric not in row:
        raise InvalidInputError(f"method {method!r} has no metric {metric!r} (has {sorted(row)})")
    cell = row[metric]
    if isinstance(cell, (tuple, list)) and len(cell) == 2:
        return float(cell[0]), float(cell[1])
    return float(cell), 0.0


def plot_metric_bars(
    table: Mapping[str, Mapping[str, Any]],
    metric: str,
    *,
    ax: Axes | None = None,
    highlight: str | None = None,
    reference: Mapping[str, float] | None = None,
    ylabel: str | None = None,
    fmt: str = "{:.3g}",
) -> Axes:
    """Bar chart of one metric across methods (e.g. a row of Table 1).

    Args:
        table: method -> {metric -> value or ``(mean, std)``}; bars keep the mapping's order.
        metric: which metric to draw.
        highlight: method drawn dark blue (the others light blue), e.g. ``"IRL-TP"``.
        reference: method -> the paper's value, drawn as black diamonds for comparison.
        ylabel: axis label (default the metric's name); fmt: format of the value labels.

    Returns:
        The Axes; its `BarContainer` holds one bar per method (NaN values drawn as ``n/a``).
    """
    if not table:
        raise InvalidInputError("plot_metric_bars needs at least one method")
    ax = _axes(ax, figsize=(6.0, 4.0))
    methods = list(table)
    vals, errs = np.array([_metric_value(table, m, metric) for m in methods]).T
    colors = [COLORS["trajectory"] if m == highlight else COLORS["free"] for m in methods]
    heights = np.nan_to_num(vals, nan=0.0)
    bars = ax.bar(
        methods,
        heights,
        yerr=np.where(errs > 0, errs, np.nan),
        color=colors,
        edgecolor="black",
        linewidth=0.6,
        capsize=3,
    )
    ax.bar_label(bars, labels=["n/a" if np.isnan(v) else fmt.format(v) for v in vals], padding=2)
    if reference:
        known = [(i, reference[m]) for i, m in enumerate(methods) if m in reference]
        if known:
            idx, ref = zip(*known, strict=True)
            ax.scatter(idx, ref, marker="D", color="black", zorder=5, label="paper")
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.set_ylabel(ylabel or metric)
    ax.set_title(metric)
    ax.tick_params(axis="x", rotation=30)
    return ax
