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
# # Exercise 5: the entropy ablation, SAC's automatic temperature against fixed α.
#
# IRL-TP §3.3 trains the policy with SAC, whose objective (Eq. 11) adds α · H(π(·|s)) to the
# reward; the paper tunes α automatically. What does the entropy term buy? Train one SAC agent per
# variant on the small `ReachEnv` task and measure success, return, smoothness and exploration.
# (The full-size version is ``irltp ablate entropy``; this one takes a few seconds a variant.)
# Fill in the YOUR CODE HERE box, then check with
#
#     python -m irltp_lite.exercises exercises/ex05_entropy_ablation.py
#
# Protocol (the checker re-runs one variant with the same seed, so follow it exactly):
#
# 1. For each ``name, alpha`` in ``ALPHAS``: ``agent = SAC(ReachEnv(), dataclasses.replace(
#    config.sac, alpha=alpha, seed=config.seed))``, then ``agent.learn(config.train_steps,
#    progress=False)``.
# 2. On a fresh ``ReachEnv()``, fly ``config.eval_episodes`` episodes, episode ``k`` reset with
#    ``seed=config.seed + 1000 + k``, actions ``agent.predict(obs, deterministic=True)``, until
#    terminated or truncated. Per episode: success (``info["success"]`` of the last step), return
#    (sum of rewards), smoothness (``metrics.smoothness`` of its ``(T, 2)`` actions). Average them.
# 3. Exploration: ``agent.predict(np.repeat(exploration_grid(), config.samples, axis=0),
#    deterministic=False)``, reshaped to ``(16, samples, 2)``: the std over the samples, averaged
#    over the 16 points and the 2 action dimensions.
#
# Then look at the numbers: which α explores most, which flies the smoothest, and where does the
# automatic α end up (``agent.alpha``)?

# %%
"""Exercise 5: the entropy ablation, SAC's automatic temperature against fixed α."""

import dataclasses  # noqa: F401  (you will need it)

import numpy as np  # noqa: F401

from irltp_lite.exercises.ablation import (  # noqa: F401
    ALPHAS,
    EntropyAblationConfig,
    ReachEnv,
    exploration_grid,
)
from irltp_lite.metrics import smoothness  # noqa: F401
from irltp_lite.rl import SAC  # noqa: F401

EXERCISES = ["entropy_ablation"]


# %%
def entropy_ablation(config: EntropyAblationConfig) -> dict[str, dict[str, float]]:
    """Train and measure every variant of ``ALPHAS``.

    Returns:
        ``{variant: {"success", "return", "smoothness", "exploration"}}`` for each name in
        ``ALPHAS``, every value a float.
    """
    #######################
    #   YOUR CODE HERE    #
    #######################
    raise NotImplementedError("entropy_ablation")


# %% [markdown]
# ## Check your answer
#
# Run this cell after every change: it prints `passed` or the checker's hint (and, for the
# ablations, the results table to interpret). The same check from a shell:
# `python -m irltp_lite.exercises exercises/ex05_entropy_ablation.py`.

# %%
if __name__ == "__main__":  # in Jupyter (the shell checker imports this file instead)
    from irltp_lite.exercises import check_namespace

    check_namespace(EXERCISES, globals())
