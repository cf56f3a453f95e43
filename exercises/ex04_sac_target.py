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
# # Exercise 4: SAC's soft Bellman target (Eq. 12 of the IRL-TP paper, Haarnoja et al. 2018).
#
# The critics of SAC regress onto
#
#     y = r + γ (1 − done) ( min_{i=1,2} Q̄_i(s', a') − α log π(a' | s') ),    a' ~ π(· | s')
#
# where Q̄_i are the *target* critics, a' is a fresh action sampled at the NEXT state, and ``done``
# is 1 only where s' is terminal (a time-limit truncation still bootstraps). Fill in the YOUR CODE
# HERE box, then check with
#
#     python -m irltp_lite.exercises exercises/ex04_sac_target.py
#
# The mini-batch holds everything `SAC.update` has at hand, as ``(B,)`` numpy arrays, so pick the
# right ones: ``reward``, ``done`` (terminated), ``truncated``, ``q1``/``q2`` (the current critics at
# (s, a)), ``logp`` (log π of an action sampled at s, for the actor loss), ``q1_next``/``q2_next``
# (the target critics at (s', a')) and ``logp_next`` (log π(a'|s')). The package's version is
# `irltp_lite.rl.sac.soft_bellman_target`.

# %%
"""Exercise 4: SAC's soft Bellman target (Eq. 12 of the IRL-TP paper, Haarnoja et al. 2018)."""

import numpy as np

EXERCISES = ["sac_target"]


# %%
def soft_bellman_target(batch: dict, gamma: float, alpha: float) -> np.ndarray:
    """Eq. 12: the critics' regression target.

    Args:
        batch: dict of ``(B,)`` float arrays (keys in the module docstring).
        gamma: discount γ.
        alpha: temperature α.

    Returns:
        ``(B,)`` target y.
    """
    #######################
    #   YOUR CODE HERE    #
    #######################
    raise NotImplementedError("soft_bellman_target")


# %% [markdown]
# ## Check your answer
#
# Run this cell after every change: it prints `passed` or the checker's hint (and, for the
# ablations, the results table to interpret). The same check from a shell:
# `python -m irltp_lite.exercises exercises/ex04_sac_target.py`.

# %%
if __name__ == "__main__":  # in Jupyter (the shell checker imports this file instead)
    from irltp_lite.exercises import check_namespace

    check_namespace(EXERCISES, globals())
