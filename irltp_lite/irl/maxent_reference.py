"""Textbook MaxEnt IRL passes on a `TabularMDP`: read these before `irl.maxent`.

Ziebart et al. 2008 / 2010 as in IRL-TP §3.2 (Eq. 7–8). The backward pass is soft value
iteration, ``Q = r + γ·E_{s'}[V]; V = logsumexp_a Q``, the forward pass moves the start mass
through the policy and the transitions one time step at a time. Everything is written in the
MDP's own ``(S, A, K)`` layout with no work buffers, clipping or sparse matrices; `irl.maxent`
computes the same numbers faster and the tests hold the two equal.
"""

from __future__ import annotations

import numpy as np
from scipy.special import logsumexp

from irltp_lite.geo.mdp import TabularMDP


def soft_value_iteration(
    mdp: TabularMDP,
    reward: np.ndarray,
    horizon: int,
    gamma: float = 1.0,
    causal: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Finite-horizon soft Bellman backups (Eq. 8), backward from ``V_T = 0``.

    Args:
        mdp: the MDP (slip and absorbing states included).
        reward: ``(S, A)`` r(s, a), or ``(S,)`` r(s) for every move.
        horizon: number of time steps T.
        gamma: discount γ.
        causal: ``E_{s'} V`` (maximum causal entropy) instead of ``log E_{s'} exp V``.

    Returns:
        ``(V, policy)``: ``V[t, s]`` of shape (T, S) and ``policy[t, s, a]`` of shape (T, S, A);
        absorbing states have ``V = 0`` and an all-zero policy row.
    """
    S, A = mdp.n_states, mdp.n_actions
    r = np.broadcast_to(np.asarray(reward, np.float64).reshape(S, -1), (S, A))
    P, nxt = mdp.transition_prob, mdp.transition_next  # P[s, a, k] of moving to nxt[s, a, k]
    allowed = mdp.valid & ~mdp.absorbing[:, None]
    V = np.zeros((horizon + 1, S))
    policy = np.zeros((horizon, S, A))
    for t in reversed(range(horizon)):
        if causal:
            future = (P * V[t + 1][nxt]).sum(axis=2)  # E_{s'} V_{t+1}(s')
        else:
            future = logsumexp(V[t + 1][nxt], b=P, axis=2)  # log E_{s'} exp V_{t+1}(s')
        Q = np.where(allowed, r + gamma * future, -np.inf)  # Q[s, a]
        free = ~mdp.absorbing
        V[t, free] = logsumexp(Q[free], axis=1)  # V_t(s) = log Σ_a exp Q_t(s, a)
        policy[t, free] = np.exp(Q[free] - V[t, free, None])
    return V[:horizon], policy


def expected_svf(
    mdp: TabularMDP, policy: np.ndarray, gamma: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """Forward pass (Eq. 7): ``D(s, a) = Σ_t γ^t P(s_t = s, a_t = a)`` from ``mdp.start_dist``.

    Args:
        mdp: the MDP.
        policy: ``(T, S, A)`` time-varying action probabilities.
        gamma: discount γ.

    Returns:
        ``(state, state_action)`` of shapes (S,) and (S, A); ``state`` counts the mass resting in
        absorbing states too, ``state_action`` only the moves taken.
    """
    S = mdp.n_states
    P, nxt = mdp.transition_prob, mdp.transition_next
    D = mdp.start_dist.astype(np.float64)  # D_t(s)
    state, state_action = np.zeros(S), np.zeros((S, mdp.n_actions))
    for t in range(len(policy)):  # loop over time only
        flow = D[:, None] * policy[t]  # mass taking move a in s at time t
        state += gamma**t * D
        state_action += gamma**t * flow
        D_next = np.zeros(S)
        np.add.at(D_next, nxt, flow[:, :, None] * P)  # Σ_{s,a} P(s'|s, a) flow(s, a)
        D_next[mdp.absorbing] += D[mdp.absorbing]  # absorbed mass stays put
        D = D_next
    return state, state_action
