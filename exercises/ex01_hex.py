"""Exercise 1: hex rounding and distance (the Hex(p) of Eq. 1).

Fill in the two YOUR CODE HERE boxes, then check with

    python -m irltp_lite.exercises exercises/ex01_hex.py

Cube coordinates (q, r, s) of a hex always satisfy q + r + s = 0. A continuous point maps to
fractional cube coordinates; rounding each one independently can break the constraint.
"""

import numpy as np

EXERCISES = ["hex_round", "hex_distance"]


def cube_round(frac: np.ndarray) -> np.ndarray:
    """Round fractional cube coordinates (3,) to the nearest hex (3,) int with q + r + s = 0."""
    #######################
    #   YOUR CODE HERE    #
    #######################
    raise NotImplementedError("cube_round")


def hex_distance(a: np.ndarray, b: np.ndarray) -> int:
    """Number of hex steps between cube coordinates a and b."""
    #######################
    #   YOUR CODE HERE    #
    #######################
    raise NotImplementedError("hex_distance")
