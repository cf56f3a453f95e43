"""Exercise 6: the reward-feature ablation, what the clearance/risk features of φ(s) buy.

IRL-TP §3.2 builds the reward from state features φ(s) (Eq. 3), among them the clearance to the
nearest obstacle and a risk level that peaks next to obstacles. Remove them and the planner no
longer keeps its distance. Measure it: plan with the soft-optimal (MaxEnt) policy of a linear
cell reward ``r(s) = φ(s) · w − step_cost`` with all features, then with the ``DROPPED`` columns'
weights set to 0, fly both on the same held-out scenarios with the one evaluation harness, and
compare clearance and collisions. (The full-size version is ``irltp ablate features``.)
Fill in the YOUR CODE HERE box, then check with

    python -m irltp_lite.exercises exercises/ex06_reward_feature_ablation.py

Protocol (the checker re-measures both variants):

1. Weights: ``w[k] = FEATURE_WEIGHTS.get(name_k, 0)`` over ``CELL_FEATURE_NAMES`` (in that
   order), with ``w[k] = 0`` for the names in ``DROPPED`` in the ``"no_clearance"`` variant.
2. ``plan(world, start, goal)``: ``reward = cell_features(world, goal) @ w - config.step_cost``;
   ``cells = soft_greedy_path(world, start, goal, reward, config.temperature)``; return the cell
   centres ``world.layout.cell_to_point(cells)``. Record the mean obstacle-only clearance of the
   path's cells, ``clearance(world, include_boundary=False)[world.index(cells)].mean()``.
3. ``episodes, summary = evaluate(PlannerMethod(name, plan), config.eval)``.
   Report ``summary["min_distance"]`` (closest approach to an obstacle surface in m, averaged
   over flights), ``summary["collisions_per_100"]``, and ``path_clearance`` = the mean of the
   recorded per-path clearances.
"""

import numpy as np  # noqa: F401

from irltp_lite.evaluate import PlannerMethod, evaluate  # noqa: F401
from irltp_lite.exercises.ablation import (  # noqa: F401
    DROPPED,
    FEATURE_VARIANTS,
    FEATURE_WEIGHTS,
    FeatureAblationConfig,
    soft_greedy_path,
)
from irltp_lite.features import CELL_FEATURE_NAMES, cell_features, clearance  # noqa: F401

EXERCISES = ["reward_feature_ablation"]


def reward_feature_ablation(config: FeatureAblationConfig) -> dict[str, dict[str, float]]:
    """Plan, fly and measure both variants of ``FEATURE_VARIANTS``.

    Returns:
        ``{variant: {"min_distance", "collisions_per_100", "path_clearance"}}`` for
        ``"all_features"`` and ``"no_clearance"``, every value a float.
    """
    #######################
    #   YOUR CODE HERE    #
    #######################
    raise NotImplementedError("reward_feature_ablation")
