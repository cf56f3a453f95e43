"""Exercise 7 checker: a "silent bug" in a SAC critic target (Eq. 12; Spinning Up's exercise 2.2
idea): the critics' last ``Linear(…, 1)`` gives ``(B, 1)`` Q-values while the replay buffer gives
``(B,)`` rewards, and ``(B,) + (B, 1)`` broadcasts to ``(B, B)`` without any error.

The reference is `irltp_lite.rl.sac.soft_bellman_target` on the squeezed inputs; the checker feeds
torch tensors shaped as a real update has them, including a batch of one.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch

from irltp_lite.exercises.core import ExerciseFailed
from irltp_lite.rl.sac import soft_bellman_target


def check_silent_bug(fn: Callable, *, seed: int = 0, n: int = 30) -> int:
    """Check ``fn(reward (B,), done (B,), q1_next (B, 1), q2_next (B, 1), logp_next (B,), gamma,
    alpha) -> (B,)`` against Eq. 12."""
    gen = torch.Generator().manual_seed(seed)
    rng = np.random.default_rng(seed)
    for i in range(n):
        size = 1 if i == 1 else int(rng.integers(2, 129))
        reward, logp_next = torch.randn(size, generator=gen), torch.randn(size, generator=gen)
        done = (torch.rand(size, generator=gen) < 0.3).float()
        q1, q2 = (5 + 2 * torch.randn(size, 1, generator=gen) for _ in range(2))
        gamma, alpha = float(rng.uniform(0.9, 0.999)), float(rng.uniform(0.05, 0.5))
        with torch.no_grad():
            got = fn(
                reward.clone(),
                done.clone(),
                q1.clone(),
                q2.clone(),
                logp_next.clone(),
                gamma,
                alpha,
            )
        got = torch.as_tensor(got)
        want = soft_bellman_target(reward, done, gamma, q1[:, 0], q2[:, 0], logp_next, alpha)
        if got.shape == (size, size) and size > 1:
            raise ExerciseFailed(
                f"silent_bug: the target has shape {tuple(got.shape)} = (B, B), not (B,): a (B,) "
                "tensor combined with the critics' (B, 1) output broadcasts to (B, B), and the "
                "critic loss then averages B² wrong pairs without an error; print every "
                "operand's .shape and make them all (B,) (q.squeeze(-1))"
            )
        if got.shape != want.shape:
            hint = (
                "squeeze(-1), not squeeze(): with a batch of one, squeeze() also drops the "
                "batch dimension"
                if size == 1 and got.ndim == 0
                else "every operand must be (B,): squeeze the critics' last dimension"
            )
            raise ExerciseFailed(
                f"silent_bug: target shape {tuple(got.shape)} for a batch of "
                f"{size}, expected {tuple(want.shape)}; {hint} (no broadcast "
                "left behind)"
            )
        if not torch.allclose(got.to(want.dtype), want, rtol=1e-5, atol=1e-5):
            j = int(torch.argmax((got - want).abs()))
            raise ExerciseFailed(
                f"silent_bug (batch {i}): the shape is right now but y[{j}] = {float(got[j]):.5g}, "
                f"expected {float(want[j]):.5g}; keep Eq. 12 as it was: "
                "y = r + γ (1 − done) (min(q1, q2) − α logp_next)"
            )
    return n
