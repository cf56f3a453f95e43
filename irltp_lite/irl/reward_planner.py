"""Corridor generation from a learned reward (IRL-TP §3.3, Fig. 5): plan on the potential map.

On any world a method with a learned cell reward (`irl.cell_reward.CellReward`) plans its own
corridor: soft value iteration on ``r(s, a)`` (`irl.maxent.soft_value_iteration`, the MaxEnt
policy ``π_t(a|s)``), the most likely cell path from the start to the goal under that policy
(`irl.maxent.most_likely_paths`), then the smoothing every corridor uses
(`experts.safe_smooth`). The wall-clock time of those three steps is the corridor time of
Fig. 5. No expert planner and no expert cost enter.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from irltp_lite.demos.experts import safe_smooth
from irltp_lite.errors import NoPathError
from irltp_lite.geo.mdp import TabularMDP
from irltp_lite.geo.world import HexWorld, bfs_distances
from irltp_lite.irl.cell_reward import CellReward
from irltp_lite.irl.maxent import most_likely_paths, soft_value_iteration


@dataclass(frozen=True)
class LearnedCorridor:
    """A corridor planned on a learned reward.

    Attributes:
        cells: ``(L+1, 3)`` most likely cell path, start first, goal last.
        waypoints: ``(K, 3)`` smoothed centre line (m), `experts.safe_smooth` of the cell centres.
        seconds: wall-clock planning time (soft value iteration + path + smoothing).
        log_prob: ``Σ_t log π_t(a_t|s_t)`` of the cell path.
    """

    cells: np.ndarray
    waypoints: np.ndarray
    seconds: float
    log_prob: float


def planning_horizon(
    reward: CellReward, world: HexWorld, start: np.ndarray, goal: np.ndarray
) -> int:
    """Soft value iteration horizon: the fit's, at least twice the BFS distance plus 2.

    Raises:
        NoPathError: the goal is unreachable from the start.
    """
    d = int(bfs_distances(world, goal)[int(world.index(np.asarray(start)))])
    if d < 0:
        raise NoPathError(
            f"no path from {np.asarray(start).tolist()} to {np.asarray(goal).tolist()} "
            f"in a world of shape {world.shape}"
        )
    return max(int(reward.horizon), 2 * d + 2)


def most_likely_cells(
    world: HexWorld,
    start: np.ndarray,
    goal: np.ndarray,
    reward: CellReward,
    *,
    horizon: int | None = None,
) -> tuple[np.ndarray, float]:
    """The most likely cell path ``(L+1, 3)`` of ``reward``'s MaxEnt policy and its log-prob.

    Soft value iteration on ``reward.cell_move_reward(world, goal)`` over ``horizon`` steps
    (default `planning_horizon`), then `irl.maxent.most_likely_paths` from ``start``.

    Raises:
        NoPathError: the goal is unreachable (within the horizon).
    """
    start, goal = np.asarray(start, dtype=np.int64), np.asarray(goal, dtype=np.int64)
    h = horizon or planning_horizon(reward, world, start, goal)
    mdp = TabularMDP.from_world(world, goal, start=start, features=False)
    r = reward.cell_move_reward(world, goal)
    policy = soft_value_iteration(mdp, r, horizon=h, keep_q=False).policy
    (path,), log_prob = most_likely_paths(mdp, policy, [int(world.index(start))])
    if not np.isfinite(log_prob[0]):
        raise NoPathError(f"no path to {goal.tolist()} within the planning horizon {h}")
    return world.cell(path), float(log_prob[0])


def plan_on_reward(
    world: HexWorld,
    start: np.ndarray,
    goal: np.ndarray,
    reward: CellReward,
    *,
    horizon: int | None = None,
    margin: float = 2.0,
) -> LearnedCorridor:
    """Plan the corridor of ``reward`` from ``start`` to ``goal`` on ``world`` (module docstring).

    Args:
        world, start, goal: the scenario (cells ``(3,)``).
        reward: a learned cell reward.
        horizon: soft value iteration steps (default `planning_horizon`).
        margin: clearance (m) the smoothing keeps, as `experts.plan_expert_path` does.

    Raises:
        NoPathError: the goal is unreachable.
    """

    t0 = time.perf_counter()
    cells, log_prob = most_likely_cells(world, start, goal, reward, horizon=horizon)
    waypoints = safe_smooth(world, world.layout.cell_to_point(cells), margin=margin)
    return LearnedCorridor(cells, waypoints, time.perf_counter() - t0, log_prob)


class RewardPlanner:
    """``planner(scenario) -> waypoints (K, 3)``: `plan_on_reward` as a corridor source.

    ``last`` holds the latest `LearnedCorridor` (cells, planning time).

    Args:
        reward: a learned cell reward.
        margin: smoothing clearance (m).
    """

    def __init__(self, reward: CellReward, *, margin: float = 2.0) -> None:
        self.reward = reward
        self.margin = float(margin)
        self.last: LearnedCorridor | None = None

    def __call__(self, scenario: object) -> np.ndarray:
        self.last = plan_on_reward(
            scenario.world,  # type: ignore[attr-defined]
            scenario.start,  # type: ignore[attr-defined]
            scenario.goal,  # type: ignore[attr-defined]
            self.reward,
            margin=self.margin,
        )
        return self.last.waypoints
