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
# # Exercise 5: the entropy ablation, SAC's automatic temperature against fixed α on the UAV task.
#
# IRL-TP §3.3 trains the policy with SAC, whose objective (Eq. 11) adds α · H(π(·|s)) to the
# reward; SAC can tune α automatically towards a target entropy. What does the term buy? Train one
# SAC agent per variant and seed on a small fixed UAV world (`ablation_env`: a point-mass UAV
# between hexagonal prisms, the environment's hand-made reward) and measure success, state
# coverage, the policy's action spread, its action jerk and where α ends up. The full-size
# version is ``irltp ablate entropy`` (IRL-TP, minutes per variant). Fill in the YOUR CODE HERE
# box, then run the last cell (or `python -m irltp_lite.exercises exercises/ex05_entropy_ablation.py`).
# Budget: ``config = EntropyAblationConfig.for_mode()``, about 4 min CPU in the standard mode
# (4 variants × 3 seeds × 6,000 steps), 30 s with ``IRLTP_QUICK=1``.
#
# Protocol (the checker re-runs ``alpha_0.2`` on the first seed, so follow it exactly). For each
# ``name, alpha`` in ``ALPHAS`` and each ``seed`` in ``config.seeds``:
#
# 1. ``env = CellCoverage(ablation_env(config))``; ``agent = SAC(env, dataclasses.replace(
#    config.sac, alpha=alpha, seed=seed))``; ``agent.learn(config.train_steps, progress=False)``.
# 2. Fly one episode on a fresh ``ablation_env(config)`` reset with ``seed=seed``, actions
#    ``agent.predict(obs, deterministic=True)``, until terminated or truncated; keep every
#    observation and action.
# 3. The row: ``success`` (``info["success"]`` of the last step), ``coverage``
#    (``len(env.cells)`` / the number of free cells, ``(~world.occupancy).sum()``),
#    ``action_spread`` (``agent.predict(np.repeat(states, config.samples, axis=0),
#    deterministic=False)`` reshaped to ``(T, samples, 2)``: std over the samples, averaged),
#    ``action_jerk`` (``metrics.smoothness`` of the ``(T, 2)`` actions) and ``final_alpha``
#    (``agent.alpha``).
#
# Return ``{name: [row for each seed]}``. The checker prints mean ± 95 % interval per variant.
# Then write your interpretation: which α explores most (and is that state coverage or action
# spread?), which flies the least jerkily, which succeeds, and where does the automatic α end
# relative to the fixed ones?

# %%
"""Exercise 5: the entropy ablation, SAC's automatic temperature against fixed α."""

import dataclasses  # noqa: F401  (you will need it)

import numpy as np  # noqa: F401

from irltp_lite.exercises.ablation import (  # noqa: F401
    ALPHAS,
    CellCoverage,
    EntropyAblationConfig,
    ablation_env,
)
from irltp_lite.experiments.metrics import smoothness  # noqa: F401
from irltp_lite.rl import SAC  # noqa: F401

EXERCISES = ["entropy_ablation"]


# %%
def entropy_ablation(config: EntropyAblationConfig) -> dict[str, list[dict[str, float]]]:
    """Train and measure every variant of ``ALPHAS`` on every seed of ``config.seeds``.

    Returns:
        ``{variant: [{"success", "coverage", "action_spread", "action_jerk", "final_alpha"},
        ...]}``, one row per seed in ``config.seeds`` order, every value a float.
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
