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
# # Exercise 7: a silent bug in a SAC critic target (Eq. 12).
#
# The function below runs without any error and training with it even "learns" a little, yet the
# critic target is wrong. The critics end in ``nn.Linear(hidden, 1)``, so ``q1_next`` and
# ``q2_next`` come out as ``(B, 1)``, while the replay buffer gives ``reward``, ``done`` and the
# actor gives ``logp_next`` as ``(B,)``. Find the bug, fix it in place (keep Eq. 12:
# ``y = r + γ (1 − done) (min(q1, q2) − α logp_next)``, shape ``(B,)``), then check with
#
#     python -m irltp_lite.exercises exercises/ex07_silent_bug.py
#
# Hint for the hunt: print the ``.shape`` of every intermediate for a batch of 4, and ask what
# ``((q - y) ** 2).mean()`` averages when ``q`` is ``(B, 1)`` and ``y`` is not ``(B,)``. Your fix
# must also work for a batch of one. (No YOUR CODE HERE box: the bug is somewhere below.)

# %%
"""Exercise 7: a silent bug in a SAC critic target (Eq. 12)."""

import torch

EXERCISES = ["silent_bug"]
STUB_HINT = "broadcasts to \\(B, B\\)"  # what the checker says about the unfixed function


# %%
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


# %% [markdown]
# ## Check your answer
#
# Run this cell after every change: it prints `passed` or the checker's hint (and, for the
# ablations, the results table to interpret). The same check from a shell:
# `python -m irltp_lite.exercises exercises/ex07_silent_bug.py`.

# %%
if __name__ == "__main__":  # in Jupyter (the shell checker imports this file instead)
    from irltp_lite.exercises import check_namespace

    check_namespace(EXERCISES, globals())
