"""Exercise 4 checker: SAC's soft Bellman target (Haarnoja et al. 2018; IRL-TP §3.3, Eq. 12).

The reference is `irltp_lite.rl.sac.soft_bellman_target` on random mini-batches laid out like the
ones `SAC.update` holds (current and next Q-values and log-probs side by side, so each classic
mix-up gives a recognisably different answer).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from irltp_lite.exercises.core import ExerciseFailed
from irltp_lite.rl.sac import soft_bellman_target

BATCH_KEYS = ("reward", "done", "truncated", "q1", "q2", "logp", "q1_next", "q2_next", "logp_next")


def random_batch(rng: np.random.Generator, size: int) -> dict[str, np.ndarray]:
    """A random mini-batch ``(B,)`` per key; ``done`` and ``truncated`` are 0/1 floats."""
    batch = {
        "reward": rng.normal(0.0, 1.0, size),
        "done": (rng.random(size) < 0.3).astype(np.float64),
        "truncated": (rng.random(size) < 0.3).astype(np.float64),
        "q1": rng.normal(5.0, 2.0, size),
        "q2": rng.normal(5.0, 2.0, size),
        "logp": rng.normal(-1.0, 1.0, size),
        "q1_next": rng.normal(5.0, 2.0, size),
        "q2_next": rng.normal(5.0, 2.0, size),
        "logp_next": rng.normal(-1.0, 1.0, size),
    }
    batch["truncated"] *= 1.0 - batch["done"]  # a step is terminal or truncated, not both
    return batch


def _target(
    b: dict,
    gamma: float,
    alpha: float,
    *,
    q=("q1_next", "q2_next"),
    logp: str = "logp_next",
    combine=np.minimum,
    sign: float = 1.0,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. 12 with one ingredient swapped (defaults: the right target)."""
    mask = b["done"] if mask is None else mask
    soft_v = combine(b[q[0]], b[q[1]]) - sign * alpha * b[logp]
    return b["reward"] + gamma * (1.0 - mask) * soft_v


HINTS: tuple[tuple[Callable[[dict, float, float], np.ndarray], str], ...] = (
    (
        lambda b, g, a: _target(b, g, a, mask=np.zeros_like(b["done"])),
        "no bootstrap past a terminal s': multiply the next-state value by (1 - done)",
    ),
    (
        lambda b, g, a: _target(b, g, a, mask=np.maximum(b["done"], b["truncated"])),
        "a truncated (time-limit) step still bootstraps: mask with `done` (terminated) only, "
        "not with done | truncated",
    ),
    (
        lambda b, g, a: _target(b, g, a, combine=np.maximum),
        "take the MIN of the two target critics (clipped double-Q against over-estimation), "
        "not the max",
    ),
    (
        lambda b, g, a: _target(b, g, a, combine=lambda x, y: 0.5 * (x + y)),
        "take the MIN of the two target critics, not their mean",
    ),
    (
        lambda b, g, a: _target(b, g, a, sign=-1.0),
        "sign of the entropy term: the soft value is min Q − α log π(a'|s') (−log π is the "
        "entropy bonus), not + α log π",
    ),
    (
        lambda b, g, a: _target(b, g, a, logp="logp"),
        "use log π(a'|s') of the NEXT action a' ~ π(·|s') (logp_next), not logp of the action "
        "sampled at the current state",
    ),
    (
        lambda b, g, a: _target(b, g, a, q=("q1", "q2")),
        "bootstrap from the target critics at (s', a'): q1_next, q2_next, not the current Q(s, a)",
    ),
    (
        lambda b, g, a: _target(b, g, 0.0),
        "the entropy term α log π(a'|s') is missing from the target",
    ),
    (lambda b, g, a: _target(b, 1.0, a), "the next-state value must be discounted by γ"),
)


def check_sac_target(fn: Callable, *, seed: int = 0, n: int = 50) -> int:
    """Compare ``fn(batch: dict of (B,) arrays, gamma, alpha) -> (B,)`` with
    `irltp_lite.rl.sac.soft_bellman_target`."""
    rng = np.random.default_rng(seed)
    for i in range(n):
        size = int(rng.integers(1, 65)) if i else 1  # a batch of one catches squeeze() bugs
        batch = random_batch(rng, size)
        gamma, alpha = float(rng.uniform(0.8, 0.999)), float(rng.uniform(0.05, 1.0))
        got = np.asarray(fn({k: v.copy() for k, v in batch.items()}, gamma, alpha), dtype=float)
        want = soft_bellman_target(
            batch["reward"],
            batch["done"],
            gamma,
            batch["q1_next"],
            batch["q2_next"],
            batch["logp_next"],
            alpha,
        )
        if got.shape != want.shape:
            raise ExerciseFailed(
                f"sac_target: the target must have the batch's shape {want.shape}, got "
                f"{got.shape}; check every operand is (B,), not (B, 1) or a scalar"
            )
        if np.allclose(got, want, rtol=1e-9, atol=1e-9):
            continue
        for variant, hint in HINTS:
            if np.allclose(got, variant(batch, gamma, alpha), rtol=1e-9, atol=1e-9):
                raise ExerciseFailed(f"sac_target (batch {i}): {hint}")
        j = int(np.argmax(np.abs(got - want)))
        raise ExerciseFailed(
            f"sac_target (batch {i}): y[{j}] = {got[j]:.6g}, expected {want[j]:.6g}; Eq. 12: "
            "y = r + γ (1 − done) (min(q1_next, q2_next) − α logp_next)"
        )
    return n
