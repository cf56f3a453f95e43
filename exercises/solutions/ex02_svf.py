"""Solution to exercise 2."""

import numpy as np

EXERCISES = ["expected_svf"]


def expected_svf(next_state, policy, start_dist, horizon, absorbing):
    D = np.asarray(start_dist, dtype=np.float64).copy()
    visits = np.zeros_like(D)
    for t in range(horizon):  # time outside; states and actions vectorised
        visits += D  # count D_t before moving it
        flow = D[:, None] * policy[t]  # (S, A) mass taking each move
        D_next = np.bincount(next_state.ravel(), weights=flow.ravel(), minlength=len(D))
        D_next[absorbing] += D[absorbing]  # the goal keeps its mass
        D = D_next
    return visits
