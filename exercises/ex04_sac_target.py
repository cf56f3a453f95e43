"""Exercise 4: SAC's soft Bellman target (Eq. 12 of the IRL-TP paper, Haarnoja et al. 2018).

The critics of SAC regress onto

    y = r + γ (1 − done) ( min_{i=1,2} Q̄_i(s', a') − α log π(a' | s') ),    a' ~ π(· | s')

where Q̄_i are the *target* critics, a' is a fresh action sampled at the NEXT state, and ``done``
is 1 only where s' is terminal (a time-limit truncation still bootstraps). Fill in the YOUR CODE
HERE box, then check with

    python -m irltp_lite.exercises exercises/ex04_sac_target.py

The mini-batch holds everything `SAC._update` has at hand, as ``(B,)`` numpy arrays, so pick the
right ones: ``reward``, ``done`` (terminated), ``truncated``, ``q1``/``q2`` (the current critics at
(s, a)), ``logp`` (log π of an action sampled at s, for the actor loss), ``q1_next``/``q2_next``
(the target critics at (s', a')) and ``logp_next`` (log π(a'|s')). The package's version is
`irltp_lite.rl.sac.soft_bellman_target`.
"""

import numpy as np

EXERCISES = ["sac_target"]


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
