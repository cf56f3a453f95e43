"""Solution to exercise 7: squeeze the critics' trailing dimension, (B, 1) -> (B,).

The bug: ``(B, 1) - (B,)`` broadcasts to ``(B, B)``, so every target mixed the Q-value of one
transition with the log-prob of every other, and the MSE against ``q (B, 1)`` averaged B² pairs.
``squeeze(-1)`` names the dimension: a bare ``squeeze()`` would also drop the batch dimension of a
batch of one.
"""

import torch

EXERCISES = ["silent_bug"]


def critic_target(reward, done, q1_next, q2_next, logp_next, gamma=0.99, alpha=0.2):
    min_q_next = torch.min(q1_next, q2_next).squeeze(-1)  # (B, 1) -> (B,)
    soft_value = min_q_next - alpha * logp_next
    return reward + gamma * (1.0 - done) * soft_value
