"""Heuristic and optimisation planners of Table 1 (Greedy, A*, RRT*, MIP offline, DP).

Each plans on the scenario's hex world and hands its waypoints to the experts' tracking
controller (`evaluate.fly_waypoints`); none of them sees the safety cost the expert uses.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from irltp_lite import planning as planners
from irltp_lite.experiments.evaluate import PlannerMethod
from irltp_lite.geo.world import HexWorld


def _greedy(world: HexWorld, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    return planners.greedy_best_first(world, start, goal).points


def _astar(world: HexWorld, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    return planners.astar(world, start, goal).points


def _dp(world: HexWorld, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    return planners.dp_path(world, start, goal).points


def _mip(world: HexWorld, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    return planners.mip_plan(world, start, goal).points


def rrt_star_planner(max_iter: int) -> Callable[[HexWorld, np.ndarray, np.ndarray], np.ndarray]:
    """RRT* with ``max_iter`` iterations, seeded from the scenario's ends (a rerun plans the
    same tree)."""

    def plan(world: HexWorld, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
        seed = int(world.index(start)) * 7919 + int(world.index(goal))
        return planners.rrt_star(world, start, goal, rng=seed, max_iter=max_iter).points

    return plan


def heuristic_methods(*, rrt_iterations: int = 1500) -> dict[str, PlannerMethod]:
    """Greedy best-first, A*, RRT*, MIP (offline) and DP, keyed by their table names."""
    return {
        "greedy": PlannerMethod("greedy", _greedy),
        "astar": PlannerMethod("astar", _astar),
        "rrt_star": PlannerMethod("rrt_star", rrt_star_planner(rrt_iterations)),
        "mip": PlannerMethod("mip", _mip),
        "dp": PlannerMethod("dp", _dp),
    }
