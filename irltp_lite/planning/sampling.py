"""Continuous planning in the free space of a hex world: collision checks, RRT*, path smoothing.

RRT* follows Karaman & Frazzoli (2011) (the sampling-based planners of the IRL-TP paper's related
work [19]); smoothing is shortcutting plus a centripetal Catmull-Rom curve, the "smooth path" of
the published expert cases (docs/dataset.md). Free space is the set of points whose cell Hex(p)
(Eq. 1) is inside the grid and not an obstacle (`HexWorld.points_free`).

It stays whole: RRT* and the smoothing are built on the same segment collision checks.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from irltp_lite.errors import InvalidInputError, NoPathError
from irltp_lite.planning.grid import Path, check_endpoint

if TYPE_CHECKING:
    from irltp_lite.geo.world import HexWorld

SQRT3 = float(np.sqrt(3.0))
# Unit normals of the planes that carry every cell boundary: three families of vertical planes
# through the hexagon edges of a flat-top tiling (it is symmetric under 60° rotations about a
# cell centre), then the horizontal level boundaries.
_PLANE_NORMALS = np.array(
    [[0.0, 1.0, 0.0], [-SQRT3 / 2, 0.5, 0.0], [-SQRT3 / 2, -0.5, 0.0], [0.0, 0.0, 1.0]]
)
_ON_PLANE_TOL = 1e-9  # m: a segment this close to, and parallel to, a boundary plane lies on it
_SIDE_SHIFT = 1e-6  # m: offset of the extra test points on each side of such a plane
_BATCH_PAIRS = 5000  # shortcutting checks all waypoint pairs at once up to this many pairs


# --- collision checks -------------------------------------------------------------------------


def _plane_coords(
    world: HexWorld, p0: np.ndarray, d: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(a, b, spacing)``: segment ``p0 + t d`` has plane coordinate ``a + t b``, ``(M, 4)``.

    Boundary planes sit at integer multiples of ``spacing``: ``n · p = k (sqrt(3)/2) size`` for
    the three edge normals, ``z - h_step / 2 = k h_step`` for the levels.
    """
    lay = world.layout
    a = p0 @ _PLANE_NORMALS.T
    a[:, 3] -= 0.5 * lay.h_step
    spacing = np.array([SQRT3 / 2 * lay.size] * 3 + [lay.h_step])
    return a, d @ _PLANE_NORMALS.T, spacing


def _boundary_params(
    a: np.ndarray, b: np.ndarray, spacing: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(t, segment id)``: every ``t`` in [0, 1] where a segment crosses a boundary plane.

    A superset of the true cell-boundary crossings (some planes pass through cell interiors).
    """
    lo = np.minimum(a, a + b) / spacing
    hi = np.maximum(a, a + b) / spacing
    k_lo = np.ceil(lo)
    count = np.where(np.abs(b) > 1e-12, np.floor(hi) - k_lo + 1, 0).astype(np.int64).clip(0)
    flat = count.ravel()
    which = np.repeat(np.arange(flat.size), flat)  # (segment, family) of each crossing
    k = k_lo.ravel()[which] + (np.arange(which.size) - np.repeat(np.cumsum(flat) - flat, flat))
    t = (k * spacing[which % 4] - a.ravel()[which]) / b.ravel()[which]
    return t, which // 4


def _exact_test_points(
    world: HexWorld, p0: np.ndarray, d: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Test points ``(K, 3)`` and their segment ids for the exact check of `segments_free`."""
    m = len(p0)
    a, b, spacing = _plane_coords(world, p0, d)
    t, seg = _boundary_params(a, b, spacing)
    t = np.concatenate([np.zeros(m), np.ones(m), t])
    seg = np.concatenate([np.arange(m), np.arange(m), seg])
    order = np.lexsort((t, seg))
    t, seg = t[order], seg[order]
    same = seg[1:] == seg[:-1]
    # the two ends + the midpoint of every piece between crossings (each piece lies in one cell;
    # where planes cross at one point, e.g. a hex vertex, the zero-length piece tests that point)
    t = np.concatenate([np.zeros(m), np.ones(m), 0.5 * (t[1:] + t[:-1])[same]])
    seg = np.concatenate([np.arange(m), np.arange(m), seg[1:][same]])
    points = p0[seg] + t[:, None] * d[seg]
    # Easy to miss: a segment running *along* a boundary (e.g. between two hex centres two
    # moves apart) touches the cells on both sides, but its midpoints round to one side only.
    # Test such a segment's points on both sides of that plane too.
    off = a / spacing - np.round(a / spacing)
    on_plane = (np.abs(b) <= _ON_PLANE_TOL) & (np.abs(off) * spacing <= _ON_PLANE_TOL)
    extra_pts, extra_seg = [points], [seg]
    for fam in np.flatnonzero(on_plane.any(axis=0)):  # at most the 4 plane families
        rows = on_plane[seg, fam]
        shift = _SIDE_SHIFT * _PLANE_NORMALS[fam]
        extra_pts += [points[rows] + shift, points[rows] - shift]
        extra_seg += [seg[rows], seg[rows]]
    return np.concatenate(extra_pts), np.concatenate(extra_seg)


def segments_free(
    world: HexWorld, p0: np.ndarray, p1: np.ndarray, *, max_step: float | None = None
) -> np.ndarray:
    """Bool ``(M,)``: each straight segment ``p0[i] -> p1[i]`` (metres) stays in free space.

    With ``max_step=None`` the check is exact: the segment is cut at every crossing with a
    cell-boundary plane and tested at its ends and at the midpoint of every piece (each piece
    lies in one cell), so no obstacle corner can be cut between samples; a segment lying in a boundary
    plane counts as touching the cells on both sides (conservative). With a number, points no more
    than ``max_step`` apart are tested instead (the environments' sub-stepping rule).

    Args:
        world: the hex world.
        p0, p1: ``(M, 3)`` or ``(3,)`` segment ends.
        max_step: sample spacing (m) for the sampled check, or None for the exact one.
    """
    p0 = np.atleast_2d(np.asarray(p0, dtype=np.float64))
    p1 = np.atleast_2d(np.asarray(p1, dtype=np.float64))
    p0, p1 = np.broadcast_arrays(p0, p1)
    d = p1 - p0
    m = len(p0)
    if max_step is None:
        points, seg = _exact_test_points(world, p0, d)
    else:
        if not max_step > 0:
            raise InvalidInputError(f"max_step must be > 0, got {max_step}")
        n = np.maximum(1, np.ceil(np.linalg.norm(d, axis=1) / max_step).astype(np.int64)) + 1
        seg = np.repeat(np.arange(m), n)
        t = (np.arange(seg.size) - np.repeat(np.cumsum(n) - n, n)) / (n[seg] - 1)
        points = p0[seg] + t[:, None] * d[seg]
    hits = ~world.points_free(points)
    return np.bincount(seg[hits], minlength=m) == 0


def segment_free(
    world: HexWorld, p0: np.ndarray, p1: np.ndarray, *, max_step: float | None = None
) -> bool:
    """True when the segment ``p0 -> p1`` (``(3,)`` metres) stays in free space (`segments_free`)."""
    return bool(segments_free(world, p0, p1, max_step=max_step)[0])


def path_free(world: HexWorld, points: np.ndarray, *, max_step: float | None = None) -> bool:
    """True when the polyline through ``points (T, 3)`` stays in free space (all segments at once)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(points) == 1:
        return bool(world.points_free(points).all())
    return bool(segments_free(world, points[:-1], points[1:], max_step=max_step).all())


# --- RRT* -------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class RRTTree:
    """The tree grown by `rrt_star_tree`.

    Attributes:
        points: ``(n_nodes, 3)`` node positions (m); node 0 is the start.
        parent: ``(n_nodes,)`` parent index (-1 for the root).
        cost: ``(n_nodes,)`` path length from the root (m).
        goal_links: indices of nodes joined to the goal by a free segment of at most ``step``.
        goal: ``(3,)`` goal point (m).
    """

    points: np.ndarray
    parent: np.ndarray
    cost: np.ndarray
    goal_links: np.ndarray
    goal: np.ndarray

    def branch(self, node: int) -> np.ndarray:
        """Points ``(K, 3)`` from the root to ``node``."""
        order = [int(node)]
        while self.parent[order[-1]] >= 0:
            order.append(int(self.parent[order[-1]]))
        return self.points[order[::-1]]


def rrt_star_tree(
    world: HexWorld,
    start: np.ndarray,
    goal: np.ndarray,
    *,
    rng: np.random.Generator | int,
    max_iter: int = 1500,
    step: float | None = None,
    radius: float | None = None,
    goal_bias: float = 0.1,
) -> RRTTree:
    """Grow the RRT* tree of `rrt_star` (same arguments) and return it whole (e.g. to draw it)."""
    start, goal = check_endpoint(world, start, "start"), check_endpoint(world, goal, "goal")
    rng = np.random.default_rng(rng)
    lay = world.layout
    step = float(step if step is not None else max(SQRT3 * lay.size, lay.h_step))
    radius = float(radius if radius is not None else 2.0 * step)
    if not (max_iter >= 1 and step > 0 and radius > 0 and 0.0 <= goal_bias <= 1.0):
        raise InvalidInputError(
            f"rrt_star needs max_iter >= 1, step > 0, radius > 0, goal_bias in [0, 1]; got "
            f"{max_iter}, {step}, {radius}, {goal_bias}"
        )
    x_start, x_goal = lay.cell_to_point(start), lay.cell_to_point(goal)
    low, high = world.bounds
    if world.shape[2] == 1:  # a single level: stay in its plane (the 2D environment's case)
        low[2] = high[2] = x_start[2]
    pos = np.empty((max_iter + 1, 3))
    cost = np.empty(max_iter + 1)
    parent = np.full(max_iter + 1, -1, dtype=np.int64)
    children: list[set[int]] = [set()]
    pos[0], cost[0], n = x_start, 0.0, 1
    goal_links = [0] if np.array_equal(start, goal) else []
    for _ in range(max_iter if not goal_links else 0):
        x = x_goal if rng.random() < goal_bias else rng.uniform(low, high)
        dist = np.linalg.norm(pos[:n] - x, axis=1)
        near_i = int(np.argmin(dist))
        x_new = pos[near_i] + (x - pos[near_i]) * min(1.0, step / max(dist[near_i], 1e-12))
        if not world.points_free(x_new[None])[0]:
            continue
        d_new = np.linalg.norm(pos[:n] - x_new, axis=1)
        near = np.union1d(np.flatnonzero(d_new <= radius), [near_i])
        free = segments_free(world, pos[near], x_new[None])  # symmetric: also the rewire check
        if not free.any():
            continue
        # choose parent: the cheapest collision-free neighbour
        via = np.where(free, cost[near] + d_new[near], np.inf)
        best = int(near[np.argmin(via)])
        new = n
        pos[new], cost[new], parent[new] = x_new, via.min(), best
        children[best].add(new)
        children.append(set())
        n += 1
        # rewire: neighbours that get cheaper through the new node change parent, and the
        # whole subtree below each of them gets cheaper by the same amount (easy to forget)
        better = free & (cost[new] + d_new[near] < cost[near] - 1e-12)
        for j, d_j in zip(near[better].tolist(), d_new[near][better].tolist(), strict=True):
            children[int(parent[j])].discard(j)
            parent[j] = new
            children[new].add(j)
            _propagate(cost, children, j, cost[new] + d_j - cost[j])
        if np.linalg.norm(x_goal - x_new) <= step and segments_free(world, x_new, x_goal)[0]:
            goal_links.append(new)
    return RRTTree(
        pos[:n].copy(),
        parent[:n].copy(),
        cost[:n].copy(),
        np.asarray(goal_links, dtype=np.int64),
        x_goal,
    )


def rrt_star(
    world: HexWorld,
    start: np.ndarray,
    goal: np.ndarray,
    *,
    rng: np.random.Generator | int,
    max_iter: int = 1500,
    step: float | None = None,
    radius: float | None = None,
    goal_bias: float = 0.1,
) -> Path:
    """RRT* from the centre of ``start`` to the centre of ``goal`` in continuous free space.

    Each iteration samples a point in ``world.bounds`` (the goal with probability ``goal_bias``;
    in the plane ``z = 0`` for a one-level world), steers from the nearest tree node by at most
    ``step``, picks the cheapest collision-free parent among the nodes within ``radius`` (fixed
    radius), and rewires those neighbours through the new node when that is shorter (costs of
    their subtrees are updated). Nodes
    within ``step`` of the goal with a free segment to it are goal candidates; after
    ``max_iter`` iterations the cheapest is returned. Segments use the exact `segments_free`.

    Args:
        world: the hex world.
        start, goal: ``(3,)`` free cells.
        rng: random generator or seed.
        max_iter: number of samples.
        step: steering distance (m); default ``max(sqrt(3) * size, h_step)`` (one move).
        radius: rewiring radius (m); default ``2 * step``.
        goal_bias: probability of sampling the goal.

    Returns:
        `Path` with ``cost`` = length (m), ``cells`` = Hex(p) of the waypoints, ``expanded`` =
        tree size.

    Raises:
        InvalidInputError: bad start/goal/parameters.
        NoPathError: no tree node reached the goal within ``max_iter`` samples.
    """
    t0 = time.perf_counter()
    tree = rrt_star_tree(
        world,
        start,
        goal,
        rng=rng,
        max_iter=max_iter,
        step=step,
        radius=radius,
        goal_bias=goal_bias,
    )
    if not len(tree.goal_links):
        raise NoPathError(
            f"rrt_star: no path from start {np.asarray(start).tolist()} to goal "
            f"{np.asarray(goal).tolist()} found in {max_iter} samples "
            f"({len(tree.points)} tree nodes); raise max_iter"
        )
    links = tree.goal_links
    total = tree.cost[links] + np.linalg.norm(tree.points[links] - tree.goal, axis=1)
    points = np.vstack([tree.branch(int(links[np.argmin(total)])), tree.goal])
    points = _drop_repeats(points)  # the last node may be the goal itself
    return Path(
        world.layout.point_to_cell(points),
        points,
        float(total.min()),
        "rrt_star",
        len(tree.points),
        time.perf_counter() - t0,
    )


def _propagate(cost: np.ndarray, children: list[set[int]], root: int, delta: float) -> None:
    """Add ``delta`` to the cost of ``root`` and of its whole subtree (after a rewire)."""
    stack = [root]
    while stack:
        i = stack.pop()
        cost[i] += delta
        stack.extend(children[i])


# --- smoothing --------------------------------------------------------------------------------


def shortcut(world: HexWorld, points: np.ndarray) -> np.ndarray:
    """Greedy line-of-sight shortcutting: from each kept waypoint jump to the farthest later one
    joined to it by a free segment (the next one when none is). ``(T, 3) -> (K, 3)``, K <= T."""
    n = len(points)
    visible = None
    if n * (n - 1) // 2 <= _BATCH_PAIRS:  # short paths: every pair in one vectorised call
        a, b = np.triu_indices(n, 1)
        visible = np.zeros((n, n), dtype=bool)
        visible[a, b] = segments_free(world, points[a], points[b])
    kept, i = [0], 0
    while i < n - 1:
        later = np.arange(i + 1, n)
        if visible is not None:
            free = visible[i, later]
        else:
            free = segments_free(world, np.broadcast_to(points[i], (len(later), 3)), points[later])
        free[0] = True  # keep the next waypoint even if the input itself collides there
        i = int(later[np.flatnonzero(free)[-1]])
        kept.append(i)
    return points[kept]


def _random_shortcuts(
    world: HexWorld, points: np.ndarray, rng: np.random.Generator, n_trials: int
) -> np.ndarray:
    """Join two random points on different segments when the straight line between is free."""
    for _ in range(n_trials):
        if len(points) < 3:
            break
        i, j = np.sort(rng.choice(len(points) - 1, size=2, replace=False))
        a = points[i] + rng.random() * (points[i + 1] - points[i])
        b = points[j] + rng.random() * (points[j + 1] - points[j])
        if segments_free(world, a, b)[0]:
            points = np.vstack([points[: i + 1], a, b, points[j + 1 :]])
    return points


def catmull_rom(waypoints: np.ndarray, counts: np.ndarray, alpha: float = 0.5) -> list[np.ndarray]:
    """Centripetal Catmull-Rom spans through ``waypoints (K, 3)``.

    Span ``k`` runs from waypoint ``k`` to ``k+1`` and is sampled at ``counts[k] + 1`` points
    (both ends included). The end tangents come from mirrored phantom points.
    """
    P = np.vstack([2 * waypoints[0] - waypoints[1], waypoints, 2 * waypoints[-1] - waypoints[-2]])
    spans = []
    for k in range(len(waypoints) - 1):
        p0, p1, p2, p3 = P[k : k + 4]
        t1 = np.linalg.norm(p1 - p0) ** alpha
        t2 = t1 + np.linalg.norm(p2 - p1) ** alpha
        t3 = t2 + np.linalg.norm(p3 - p2) ** alpha
        t = np.linspace(t1, t2, counts[k] + 1)[:, None]
        a1 = ((t1 - t) * p0 + t * p1) / t1  # Barry-Goldman pyramid, knots (0, t1, t2, t3)
        a2 = ((t2 - t) * p1 + (t - t1) * p2) / (t2 - t1)
        a3 = ((t3 - t) * p2 + (t - t2) * p3) / (t3 - t2)
        b1 = ((t2 - t) * a1 + t * a2) / t2
        b2 = ((t3 - t) * a2 + (t - t1) * a3) / (t3 - t1)
        span = ((t2 - t) * b1 + (t - t1) * b2) / (t2 - t1)
        span[0], span[-1] = p1, p2  # exact ends, so neighbouring spans join
        spans.append(span)
    return spans


def _drop_repeats(points: np.ndarray) -> np.ndarray:
    """``points`` without consecutive duplicates (zero-length spans break the curve's knots)."""
    return points[np.concatenate([[True], np.any(np.diff(points, axis=0) != 0, axis=1)])]


def _span_counts(total: int, seg_len: np.ndarray) -> np.ndarray:
    """Segments per span: ``total`` shared by length (largest remainders), at least 2 each."""
    raw = total * seg_len / seg_len.sum()
    counts = np.maximum(2, np.floor(raw)).astype(np.int64)
    missing = total - int(counts.sum())
    if missing > 0:  # at most one per span, since floor loses less than 1 a span
        counts[np.argsort(counts - raw)[:missing]] += 1
    return counts


def smooth_path(
    world: HexWorld,
    path: Path,
    *,
    n_points: int | None = None,
    rng: np.random.Generator | int | None = None,
    n_random: int = 50,
) -> Path:
    """Shortcut a path, then fit a centripetal Catmull-Rom curve through the kept waypoints.

    1. greedy line-of-sight shortcutting (`shortcut`); with ``rng``, also ``n_random`` random
       shortcuts between points on two segments;
    2. a Catmull-Rom curve through the kept waypoints, ``n_points`` samples in all, shared
       between the spans by length;
    3. every span whose sampled polyline leaves free space (exact `segments_free`) is replaced
       by the straight segment between its two waypoints, which step 1 checked free.

    So the result is collision-free whenever the input polyline is, and starts and ends at the
    input's end points.

    Args:
        world: the hex world.
        path: the path to smooth (e.g. from `astar` or `rrt_star`).
        n_points: points of the output (exactly, unless that leaves a span fewer than 2
            segments: then more); default one per ``size / 2`` metres of the shortcut path.
            The published expert cases use 120.
        rng: optional generator or seed for the random shortcuts.
        n_random: number of random shortcut trials when ``rng`` is given.

    Returns:
        `Path` named ``path.planner + "+smooth"``, ``cost`` = its length (m), ``cells`` = Hex(p)
        of each point, ``seconds`` = input's planning time + smoothing time.
    """
    t0 = time.perf_counter()
    pts = _drop_repeats(path.points)
    name = path.planner + "+smooth"
    if len(pts) < 2:
        return Path(path.cells[:1], pts, 0.0, name, path.expanded, path.seconds)
    way = shortcut(world, pts)
    if rng is not None:
        way = _random_shortcuts(world, way, np.random.default_rng(rng), n_random)
        way = shortcut(world, _drop_repeats(way))
    seg_len = np.linalg.norm(np.diff(way, axis=0), axis=1)
    if n_points is None:
        n_points = int(np.ceil(seg_len.sum() / (0.5 * world.layout.size))) + 1
    if n_points < 2:
        raise InvalidInputError(f"n_points must be >= 2, got {n_points}")
    counts = _span_counts(n_points - 1, seg_len)
    if len(way) == 2:
        spans = [np.linspace(way[0], way[1], counts[0] + 1)]
    else:
        spans = catmull_rom(way, counts)
    # one vectorised check of every span's sampled segments, then the per-span verdict
    span_id = np.repeat(np.arange(len(spans)), counts)
    starts = np.vstack([sp[:-1] for sp in spans])
    ends = np.vstack([sp[1:] for sp in spans])
    blocked = np.bincount(span_id[~segments_free(world, starts, ends)], minlength=len(spans))
    for k in np.flatnonzero(blocked):
        spans[k] = np.linspace(way[k], way[k + 1], counts[k] + 1)  # fallback: the polyline
    points = np.vstack([spans[0]] + [s[1:] for s in spans[1:]])
    cells = world.layout.point_to_cell(points)
    length = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
    return Path(cells, points, length, name, path.expanded, path.seconds + time.perf_counter() - t0)
