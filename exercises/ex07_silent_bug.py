"""Exercise 7: a silent bug in a SAC critic target (Eq. 12).

The function below runs without any error and training with it even "learns" a little, yet the
critic target is wrong. The critics end in ``nn.Linear(hidden, 1)``, so ``q1_next`` and
``q2_next`` come out as ``(B, 1)``, while the replay buffer gives ``reward``, ``done`` and the
actor gives ``logp_next`` as ``(B,)``. Find the bug, fix it in place (keep Eq. 12:
``y = r + γ (1 − done) (min(q1, q2) − α logp_next)``, shape ``(B,)``), then check with

    python -m irltp_lite.exercises exercises/ex07_silent_bug.py

Hint for the hunt: print the ``.shape`` of every intermediate for a batch of 4, and ask what
``((q - y) ** 2).mean()`` averages when ``q`` is ``(B, 1)`` and ``y`` is not ``(B,)``. Your fix
must also work for a batch of one. (No YOUR CODE HERE box: the bug is somewhere below.)
"""

import torch

EXERCISES = ["silent_bug"]
STUB_HINT = "broadcasts to \\(B, B\\)"  # what the checker says about the unfixed function


def critic_target(
    reward: torch.Tensor,
    done: torch.Tensor,
    q1_next: torch.Tensor,
    q2_next: torch.Tensor,
    logp_next: torch.Tensor,
    gamma: float = 0.99,
    alpha: float = 0.2,
) -> torch.Tensor:
    """Soft Bellman target of SAC (Eq. 12).

    Args:
        reward, done, logp_next: ``(B,)``.
        q1_next, q2_next: ``(B, 1)`` target critics at (s', a'), straight from the network.
        gamma: discount γ.
        alpha: temperature α.

    Returns:
        ``(B,)`` target y.
    """
    min_q_next = torch.min(q1_next, q2_next)  # clipped double-Q
    soft_value = min_q_next - alpha * logp_next  # entropy bonus
    return reward + gamma * (1.0 - done) * soft_value
