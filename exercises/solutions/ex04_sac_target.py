"""Solution to exercise 4."""

import numpy as np

EXERCISES = ["sac_target"]


def soft_bellman_target(batch, gamma, alpha):
    min_q_next = np.minimum(batch["q1_next"], batch["q2_next"])  # clipped double-Q
    soft_value = min_q_next - alpha * batch["logp_next"]  # + entropy bonus −α log π(a'|s')
    return batch["reward"] + gamma * (1.0 - batch["done"]) * soft_value  # no bootstrap if terminal
