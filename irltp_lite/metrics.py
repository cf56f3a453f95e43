"""The metrics of the IRL-TP paper's Tables 1–2 and Fig. 5, defined once (formulas: docs/metrics.md).

Every function is pure numpy on arrays of one episode or of many; the evaluation harness
(`irltp_lite.evaluate`) fills an `Episode` per run and aggregates with `summarize`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from irltp_lite.errors import InvalidInputError
from irltp_lite.world import bfs_layers


@dataclass(frozen=True, eq=False)
class Episode:
    """One flight, as the metrics need it.

    Args:
        positions: ``(T+1, 3)`` UAV positions (m), start first.
        actions: ``(T, 3)`` normalised actions in ``[-1, 1]`` (for grid methods, unit move vectors).
        clearances: ``(T+1,)`` distance from each position to the nearest obstacle surface (m).
        energy: Σ P(v, a)·dt over the flight (J).
        dt: control period (s).
        success: reached the goal with no collision before the step limit.
        collided: ended in a collision.
        plan_seconds: wall time spent producing the path and its corridor (Fig. 5), if measured.
        corridor_area: safe corridor area (m², Fig. 5), if measured.
    """

    positions: np.ndarray
    actions: np.ndarray
    clearances: np.ndarray
    energy: float
    dt: float
    success: bool
    collided: bool
    plan_seconds: float = float("nan")
    corridor_area: float = float("nan")
    extra: dict = field(default_factory=dict)

    @property
    def n_steps(self) -> int:
        return int(len(self.positions) - 1)


def trajectory_length(positions: np.ndarray) -> float:
    """Σ ‖p_{t+1} − p_t‖ over ``(T+1, 3)`` positions (m)."""
    positions = np.asarray(positions, dtype=np.float64)
    return float(np.linalg.norm(np.diff(positions, axis=0), axis=1).sum())


def instability(positions: np.ndarray, *, min_step: float = 1e-6) -> float:
    """Mean absolute heading change between consecutive steps (rad).

    The heading of a step is the direction of its displacement ``p_{t+1} − p_t``; the change is
    the 3D angle between consecutive headings. Steps shorter than ``min_step`` (hovering) have no
    heading and are dropped. 0 for a straight flight.
    """
    steps = np.diff(np.asarray(positions, dtype=np.float64), axis=0)
    norms = np.linalg.norm(steps, axis=1)
    steps = steps[norms > min_step] / norms[norms > min_step, None]
    if len(steps) < 2:
        return 0.0
    cos = np.clip((steps[1:] * steps[:-1]).sum(axis=1), -1.0, 1.0)
    return float(np.mean(np.arccos(cos)))


def smoothness(actions: np.ndarray) -> float:
    """Mean ‖a_{t+1} − a_t‖ of normalised ``(T, A)`` actions (0 for constant actions)."""
    actions = np.asarray(actions, dtype=np.float64)
    if len(actions) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(actions, axis=0), axis=1).mean())


def convergence_episode(
    successes: Sequence[bool], *, window: int = 20, fraction: float = 0.9
) -> int:
    """First training episode after which the ``window``-episode moving success rate stays at or
    above ``fraction`` × its final value; ``len(successes)`` if it never settles.

    Args:
        successes: ``(E,)`` per-episode success flags in training order.
    """
    s = np.asarray(successes, dtype=np.float64)
    if len(s) < window:
        return int(len(s))
    moving = np.convolve(
        s, np.ones(window) / window, mode="valid"
    )  # moving[k] ends at ep k+window-1
    final = moving[-1]
    if final <= 0:
        return int(len(s))
    below = np.flatnonzero(moving < fraction * final)
    first_ok = 0 if len(below) == 0 else below[-1] + 1
    return int(first_ok + window)


def bootstrap_ci(
    values: Sequence[float], *, level: float = 0.95, n_boot: int = 2000, seed: int = 0
) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of ``values`` (rates: pass 0/1 flags)."""
    x = np.asarray(values, dtype=np.float64)
    if len(x) == 0:
        return (float("nan"), float("nan"))
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, len(x), (n_boot, len(x)))].mean(axis=1)
    lo, hi = np.quantile(means, [(1 - level) / 2, (1 + level) / 2])
    return float(lo), float(hi)


def corridor_cells(
    trajectory_cells: np.ndarray,
    clearance: np.ndarray,
    neighbor_table: np.ndarray,
    *,
    d_safe: float,
) -> np.ndarray:
    """Safe corridor of Fig. 5: free cells within one move of the trajectory's cells with
    clearance ≥ ``d_safe``, kept if connected to the trajectory.

    Args:
        trajectory_cells: ``(K,)`` flat indices of the cells the trajectory visits.
        clearance: ``(n_cells,)`` clearance of each cell (in the unit of ``d_safe``), ``-inf`` or
            negative for obstacles.
        neighbor_table: ``(n_cells, 8)`` next-state indices, ``-1`` for invalid moves.
    Returns:
        ``(M,)`` sorted flat indices of the corridor cells.
    """
    visited = np.unique(np.asarray(trajectory_cells, dtype=np.int64))
    ring = neighbor_table[visited].ravel()
    candidates = np.unique(np.concatenate([visited, ring[ring >= 0]]))
    safe = candidates[clearance[candidates] >= d_safe]
    # connectivity: grow from the safe trajectory cells through safe candidates only
    blocked = np.iinfo(np.int64).max  # cells that are not safe candidates are never entered
    dist = np.full(len(clearance), blocked)
    dist[safe] = -1
    frontier = np.intersect1d(visited, safe)
    dist[frontier] = 0
    bfs_layers(neighbor_table, dist, frontier)
    return np.flatnonzero((dist >= 0) & (dist != blocked))


METRIC_NAMES = (
    "success_rate",
    "success_ci_low",
    "success_ci_high",
    "trajectory_length",
    "min_distance",
    "instability",
    "smoothness",
    "collisions_per_100",
    "energy",
    "flight_time",
    "corridor_time",
    "safe_area",
)


def summarize(episodes: Sequence[Episode], *, seed: int = 0) -> dict[str, float]:
    """Aggregate episodes into the table metrics (docs/metrics.md).

    Length, energy, flight time and instability average over successful episodes (NaN when none
    succeeded); min distance, smoothness and the corridor figures over all episodes.
    """
    if not episodes:
        raise InvalidInputError("summarize needs at least one episode")
    success = np.array([e.success for e in episodes], dtype=np.float64)
    ok = [e for e in episodes if e.success]
    lo, hi = bootstrap_ci(success, seed=seed)

    def mean(values: list[float]) -> float:
        values = [v for v in values if np.isfinite(v)]
        return float(np.mean(values)) if values else float("nan")

    return {
        "episodes": len(episodes),
        "success_rate": float(success.mean()),
        "success_ci_low": lo,
        "success_ci_high": hi,
        "trajectory_length": mean([trajectory_length(e.positions) for e in ok]),
        "min_distance": mean([float(np.min(e.clearances)) for e in episodes]),
        "instability": mean([instability(e.positions) for e in ok]),
        "smoothness": mean([smoothness(e.actions) for e in episodes]),
        "collisions_per_100": 100.0 * float(np.mean([e.collided for e in episodes])),
        "energy": mean([e.energy for e in ok]),
        "flight_time": mean([e.n_steps * e.dt for e in ok]),
        "corridor_time": mean([e.plan_seconds for e in episodes]),
        "safe_area": mean([e.corridor_area for e in episodes]),
    }
