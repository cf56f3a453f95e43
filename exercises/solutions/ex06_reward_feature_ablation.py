"""Solution to exercise 6."""

import numpy as np

from irltp_lite.evaluate import PlannerMethod, evaluate
from irltp_lite.exercises.ablation import (
    DROPPED,
    FEATURE_VARIANTS,
    FEATURE_WEIGHTS,
    soft_greedy_path,
)
from irltp_lite.features import CELL_FEATURE_NAMES, cell_features, clearance

EXERCISES = ["reward_feature_ablation"]


def reward_feature_ablation(config):
    results = {}
    for variant in FEATURE_VARIANTS:
        dropped = DROPPED if variant == "no_clearance" else ()
        w = np.array(
            [0.0 if n in dropped else FEATURE_WEIGHTS.get(n, 0.0) for n in CELL_FEATURE_NAMES]
        )
        path_clearance = []

        def plan(world, start, goal, w=w, path_clearance=path_clearance):
            reward = cell_features(world, goal) @ w - config.step_cost
            cells = soft_greedy_path(world, start, goal, reward, config.temperature)
            clear = clearance(world, include_boundary=False)[world.index(cells)]
            path_clearance.append(clear.mean())
            return world.layout.cell_to_point(cells)

        _, summary = evaluate(PlannerMethod(variant, plan), config.eval)
        results[variant] = {
            "min_distance": float(summary["min_distance"]),
            "collisions_per_100": float(summary["collisions_per_100"]),
            "path_clearance": float(np.mean(path_clearance)),
        }
    return results
