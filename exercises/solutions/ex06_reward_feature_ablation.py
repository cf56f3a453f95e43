"""Solution to exercise 6."""

import numpy as np

from irltp_lite.exercises.feature_ablation import (
    FEATURE_VARIANTS,
    expert_reference,
    fly_learned_plans,
    route_agreement,
    train_seeds,
)
from irltp_lite.irl.cell_reward import FitConfig, fit_cell_reward
from irltp_lite.irl.preference_experts import mean_clearance, preference_cases

EXERCISES = ["reward_feature_ablation"]


def reward_feature_ablation(config):
    demos = preference_cases("clearance", train_seeds(config), config.shape, config.density)
    experts = expert_reference(config)
    results = {}
    for variant, group in FEATURE_VARIANTS.items():
        fit = FitConfig(candidates=((group, "lbfgs"),), seed=config.seed)
        reward = fit_cell_reward(demos, config=fit)
        corridors, summary = fly_learned_plans(variant, reward, config)
        results[variant] = {
            "path_clearance": mean_clearance(experts, [c.cells for c in corridors]),
            "route_agreement": float(
                np.mean(
                    [
                        route_agreement(c.cells, e.path)
                        for c, e in zip(corridors, experts, strict=True)
                    ]
                )
            ),
            "min_distance": float(summary["min_distance"]),
            "collisions_per_100": float(summary["collisions_per_100"]),
        }
    return results
