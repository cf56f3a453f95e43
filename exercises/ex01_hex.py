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
# # Exercise 1: hex rounding and distance (the Hex(p) of Eq. 1).
#
# Fill in the two YOUR CODE HERE boxes, then check with
#
#     python -m irltp_lite.exercises exercises/ex01_hex.py
#
# Cube coordinates (q, r, s) of a hex always satisfy q + r + s = 0. A continuous point maps to
# fractional cube coordinates; rounding each one independently can break the constraint.

# %%
"""Exercise 1: hex rounding and distance (the Hex(p) of Eq. 1)."""

import numpy as np

EXERCISES = ["hex_round", "hex_distance"]


# %%
def cube_round(frac: np.ndarray) -> np.ndarray:
    """Round fractional cube coordinates (3,) to the nearest hex (3,) int with q + r + s = 0."""
    #######################
    #   YOUR CODE HERE    #
    #######################
    raise NotImplementedError("cube_round")


# %%
def hex_distance(a: np.ndarray, b: np.ndarray) -> int:
    """Number of hex steps between cube coordinates a and b."""
    #######################
    #   YOUR CODE HERE    #
    #######################
    raise NotImplementedError("hex_distance")


# %% [markdown]
# ## Check your answer
#
# Run this cell after every change: it prints `passed` or the checker's hint (and, for the
# ablations, the results table to interpret). The same check from a shell:
# `python -m irltp_lite.exercises exercises/ex01_hex.py`.

# %%
if __name__ == "__main__":  # in Jupyter (the shell checker imports this file instead)
    from irltp_lite.exercises import check_namespace

    check_namespace(EXERCISES, globals())
