"""Solution to exercise 3."""

import numpy as np

EXERCISES = ["soft_value_iteration"]


def soft_value_iteration(next_state, valid, absorbing, reward, horizon):
    S, A = next_state.shape
    allowed = valid & ~absorbing[:, None]
    V = np.zeros((horizon + 1, S))
    policy = np.zeros((horizon, S, A))
    for t in range(horizon - 1, -1, -1):  # backward in time from V_T = 0
        Q = reward[:, None] + V[t + 1][next_state]  # r(s) + V_{t+1}(s')
        Q = np.where(allowed, Q, -np.inf)
        m = Q.max(axis=1)
        m = np.where(np.isfinite(m), m, 0.0)  # absorbing rows: all -inf
        expQ = np.exp(Q - m[:, None])  # <= 1: no overflow
        Z = expQ.sum(axis=1)
        V[t] = np.where(absorbing, 0.0, m + np.log(np.where(absorbing, 1.0, Z)))
        policy[t] = np.where(allowed, expQ / np.where(Z > 0, Z, 1.0)[:, None], 0.0)
    return V[:horizon], policy
