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
# # Exercise 3: soft value iteration in log space, the MaxEnt IRL backward pass.
#
# IRL-TP §3.2 (Ziebart et al. 2008/2010): under p(τ) ∝ exp Σ_t r(s_t) (Eq. 8) the expert's policy
# is the soft-optimal one. With a finite horizon T, deterministic moves and no discount:
#
#     V_T(s)       = 0
#     Q_t(s, a)    = r(s) + V_{t+1}(next_state[s, a])        for valid moves (reward of s, not s')
#     V_t(s)       = log Σ_{valid a} exp Q_t(s, a)          (log-sum-exp, NOT max)
#     π_t(a | s)   = exp(Q_t(s, a) - V_t(s))                 (0 for invalid moves)
#
# Absorbing states (the goal, cells with no valid move) have V_t = 0 and an all-zero policy row.
# Fill in the YOUR CODE HERE box, then check with
#
#     python -m irltp_lite.exercises exercises/ex03_soft_value_iteration.py
#
# The checker also feeds rewards of ±several hundred per step: exp(Q) overflows float64 there, so
# stay in log space (subtract the max before exponentiating). Do not normalise V. Loop over time
# only; vectorise over states and actions. The package's version is
# `irltp_lite.irl.maxent.soft_value_iteration`.

# %%
"""Exercise 3: soft value iteration in log space, the MaxEnt IRL backward pass."""

import numpy as np

EXERCISES = ["soft_value_iteration"]


# %%
def soft_value_iteration(
    next_state: np.ndarray,
    valid: np.ndarray,
    absorbing: np.ndarray,
    reward: np.ndarray,
    horizon: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Backward pass of MaxEnt IRL.

    Args:
        next_state: ``(S, A)`` int successor of each move (``s`` itself for invalid moves).
        valid: ``(S, A)`` bool, True where the move is allowed.
        absorbing: ``(S,)`` bool goal / dead-end states.
        reward: ``(S,)`` state reward r(s).
        horizon: number of steps ``T``.

    Returns:
        ``V (T, S)`` with ``V[t, s] = V_t(s)`` and ``policy (T, S, A)`` with
        ``policy[t, s, a] = π_t(a|s)``.
    """
    #######################
    #   YOUR CODE HERE    #
    #######################
    raise NotImplementedError("soft_value_iteration")


# %% [markdown]
# ## Check your answer
#
# Run this cell after every change: it prints `passed` or the checker's hint (and, for the
# ablations, the results table to interpret). The same check from a shell:
# `python -m irltp_lite.exercises exercises/ex03_soft_value_iteration.py`.

# %%
if __name__ == "__main__":  # in Jupyter (the shell checker imports this file instead)
    from irltp_lite.exercises import check_namespace

    check_namespace(EXERCISES, globals())
