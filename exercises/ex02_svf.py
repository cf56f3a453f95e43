# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.8
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Exercise 2: the MaxEnt IRL forward pass, expected state visitation frequencies (SVF).
#
# IRL-TP §3.2 (Ziebart et al. 2008): the gradient of the demonstrations' log-likelihood (Eq. 9) is
# μ_E − μ_π (Eq. 10), and μ_π needs how often the current soft policy visits each state. Fill in
# the YOUR CODE HERE box, then check with
#
#     python -m irltp_lite.exercises exercises/ex02_svf.py
#
# The MDP: ``S`` hex cells, ``A = 8`` moves, deterministic transitions ``next_state[s, a]`` (an
# invalid move has probability 0 in the policy). Starting from ``D_0 = start_dist``, each step
# moves the mass along the policy:
#
#     D_{t+1}(s') = Σ_s Σ_a D_t(s) π_t(a|s) [next_state[s, a] = s']    (+ the mass resting in s'
#                                                                        if s' is absorbing)
#
# and the answer is ``Σ_{t=0}^{T-1} D_t(s)``. Absorbing states (the goal, obstacle cells) have an
# all-zero policy row: mass that reaches the goal stays there for every later step, so the
# visitation sums to ``horizon × start_dist.sum()``.
#
# Loop over time only; vectorise over states and actions (``np.add.at`` or ``np.bincount`` scatter
# the mass onto its successors). The package's version is `irltp_lite.irl.maxent.expected_svf`.

# %%
"""Exercise 2: the MaxEnt IRL forward pass, expected state visitation frequencies (SVF)."""

import numpy as np

EXERCISES = ["expected_svf"]


# %%
def expected_svf(
    next_state: np.ndarray,
    policy: np.ndarray,
    start_dist: np.ndarray,
    horizon: int,
    absorbing: np.ndarray,
) -> np.ndarray:
    """Expected visits ``Σ_{t<T} P(s_t = s)`` of every state.

    Args:
        next_state: ``(S, A)`` int successor of each move.
        policy: ``(T, S, A)`` ``policy[t, s, a] = π_t(a|s)``; rows of absorbing states are 0.
        start_dist: ``(S,)`` start mass ``D_0``.
        horizon: number of steps ``T``.
        absorbing: ``(S,)`` bool, True where mass stays put (goal, dead ends).

    Returns:
        ``(S,)`` expected state visitation, summing to ``horizon * start_dist.sum()``.
    """
    #######################
    #   YOUR CODE HERE    #
    #######################
    raise NotImplementedError("expected_svf")


# %% [markdown]
# ## Check your answer
#
# Run this cell after every change: it prints `passed` or the checker's hint (and, for the
# ablations, the results table to interpret). The same check from a shell:
# `python -m irltp_lite.exercises exercises/ex02_svf.py`.

# %%
if __name__ == "__main__":  # in Jupyter (the shell checker imports this file instead)
    from irltp_lite.exercises import check_namespace

    check_namespace(EXERCISES, globals())
