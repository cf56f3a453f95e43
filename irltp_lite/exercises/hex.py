"""Exercise 1 checkers: cube rounding (Hex(p) of Eq. 1) and hex distance."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from irltp_lite.exercises.core import ExerciseFailed
from irltp_lite.geo.hexgrid import cube_distance
from irltp_lite.geo.hexgrid import cube_round as reference_round


def check_hex_round(fn: Callable, *, seed: int = 0, n: int = 200) -> int:
    """Compare ``fn(frac (3,)) -> (3,) int`` with `irltp_lite.geo.hexgrid.cube_round`."""
    rng = np.random.default_rng(seed)
    qr = rng.uniform(-20, 20, (n, 2))
    # half of the cases sit near a rounding boundary, where a naive round breaks q + r + s = 0
    qr[: n // 2] = np.round(qr[: n // 2]) + rng.choice([-0.499, 0.499, 0.501, -0.501], (n // 2, 2))
    frac = np.column_stack([qr, -qr.sum(axis=1)])
    for f in frac:
        got = np.asarray(fn(f.copy()))
        want = reference_round(f)
        if got.shape != (3,):
            raise ExerciseFailed(f"hex_round: return a (3,) array (q, r, s), got shape {got.shape}")
        if got.sum() != 0:
            raise ExerciseFailed(
                f"hex_round: {np.round(f, 3).tolist()} -> {got.tolist()} breaks q + r + s = 0; "
                "after rounding each component, recompute the one with the LARGEST rounding error "
                "from the other two"
            )
        if not np.array_equal(got, want):
            raise ExerciseFailed(
                f"hex_round: {np.round(f, 3).tolist()} -> {got.tolist()}, expected {want.tolist()}; "
                "is the component you fix the one whose |rounded - fractional| is largest?"
            )
    return n


def check_hex_distance(fn: Callable, *, seed: int = 0, n: int = 200) -> int:
    """Compare ``fn(a (3,), b (3,)) -> int`` with `irltp_lite.geo.hexgrid.cube_distance`."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        qr = rng.integers(-30, 30, (2, 2))
        a, b = (np.array([q, r, -q - r]) for q, r in qr)
        got, want = fn(a, b), int(cube_distance(a, b))
        if got != want:
            hint = (
                "you summed the component differences: divide by 2, or take their max"
                if got == 2 * want
                else "the distance is the largest absolute component difference"
            )
            raise ExerciseFailed(
                f"hex_distance: {a.tolist()} to {b.tolist()} gave {got}, expected {want}; {hint}"
            )
    return n
