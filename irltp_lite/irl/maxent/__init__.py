"""Tabular Maximum-Entropy IRL: soft value iteration, visitation frequencies, feature expectations.

Ziebart et al. 2008 (MaxEnt IRL) and Ziebart et al. 2010 (maximum causal entropy, MCE), as used by
IRL-TP (§3.2, Eq. 6–10): p(τ) ∝ exp Σ_t r(s_t, a_t) (Eq. 8), log-likelihood Eq. 9, gradient
μ_E − μ_π (Eq. 10). Read `irl.maxent_reference` first (the textbook passes, tested equal);
`kernels` holds the fast backward and forward passes, `problem` the demonstrations, features and
likelihood, `tabular` the linear-reward fit. This package re-exports all three.
"""

from __future__ import annotations

from irltp_lite.irl.maxent.kernels import (
    SoftValues,
    Trajectory,
    Visitation,
    expected_svf,
    most_likely_paths,
    soft_value_iteration,
)
from irltp_lite.irl.maxent.problem import (
    Evaluation,
    IrlProblem,
    build_problem,
    compact_features,
    evaluate_reward,
    expert_visitation,
    expert_weights,
    feature_expectation_from_policy,
    feature_expectation_from_trajectories,
    log_likelihood,
    precision_dtype,
    problem_from_occupancy,
    row_gradient,
    start_distribution,
)
from irltp_lite.irl.maxent.tabular import (
    MaxEntConfig,
    MaxEntResult,
    linear_objective,
    maxent_irl,
    progress_bar,
)

__all__ = [
    "Evaluation",
    "IrlProblem",
    "MaxEntConfig",
    "MaxEntResult",
    "SoftValues",
    "Trajectory",
    "Visitation",
    "build_problem",
    "compact_features",
    "evaluate_reward",
    "expected_svf",
    "expert_visitation",
    "expert_weights",
    "feature_expectation_from_policy",
    "feature_expectation_from_trajectories",
    "linear_objective",
    "log_likelihood",
    "maxent_irl",
    "most_likely_paths",
    "precision_dtype",
    "problem_from_occupancy",
    "progress_bar",
    "row_gradient",
    "soft_value_iteration",
    "start_distribution",
]
