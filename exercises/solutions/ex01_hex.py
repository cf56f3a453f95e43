"""Solution to exercise 1."""

import numpy as np

EXERCISES = ["hex_round", "hex_distance"]


def cube_round(frac: np.ndarray) -> np.ndarray:
    rounded = np.floor(np.asarray(frac, float) + 0.5)
    worst = int(np.argmax(np.abs(rounded - frac)))  # the component rounding moved the most
    rounded[worst] = -(rounded.sum() - rounded[worst])
    return rounded.astype(int)


def hex_distance(a: np.ndarray, b: np.ndarray) -> int:
    return int(np.abs(np.asarray(a) - np.asarray(b)).max())
