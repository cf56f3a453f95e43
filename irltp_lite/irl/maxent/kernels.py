"""MaxEnt IRL's fast kernels: soft value iteration (backward pass) and visitation (forward pass).

Ziebart et al. 2008 (MaxEnt IRL) and Ziebart et al. 2010 (maximum causal entropy, MCE), as used by
IRL-TP (§3.2, Eq. 6–10): p(τ) ∝ exp Σ_t r(s_t, a_t) (Eq. 8), log-likelihood Eq. 9, gradient
μ_E − μ_π (Eq. 10). Everything runs in log space; states are vectorised, only time is looped.

Read the reference first: `irl.maxent_reference` writes the same backward and forward passes
in a few textbook lines; this module adds the speed (action-major transposes, a CSR inflow
matrix, wrap-mode gathers, clipped exponents, reused buffers) and the tests hold the two equal.

Index order: ``V[t, s]``, ``Q[t, s, a]``, ``policy[t, s, a]`` for a finite horizon (``t`` = time
step, ``0 … horizon-1``), ``V[s]``, ``Q[s, a]``, ``policy[s, a]`` for the stationary discounted
variant. Absorbing states (goals, dead ends) have ``V = 0`` and an all-zero policy row.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from scipy import sparse

from irltp_lite.errors import DivergenceError, InvalidInputError
from irltp_lite.geo.mdp import TabularMDP

if TYPE_CHECKING:
    pass

Trajectory = tuple[np.ndarray, np.ndarray]  # (states (L+1,), actions (L,))


class SoftValues(NamedTuple):
    """Result of `soft_value_iteration` (shapes in the module docstring)."""

    V: np.ndarray
    Q: np.ndarray | None
    policy: np.ndarray


class Visitation(NamedTuple):
    """Expected (discounted) visitation counts per unit of start mass times that mass.

    ``state`` ``(S,)`` includes the mass resting in absorbing states, so it sums to the horizon
    (or ``(1 - gamma**T) / (1 - gamma)``) per unit of start mass; ``state_action`` ``(S, A)``
    counts the moves taken (zero in absorbing states).
    """

    state: np.ndarray
    state_action: np.ndarray


def _reward_as(mdp: TabularMDP, reward: np.ndarray) -> np.ndarray:
    """Reward ``(S,)`` r(s) or ``(S, A)`` r(s, a) as an ``(A, S)`` array (internal layout)."""
    reward = np.asarray(reward, dtype=np.float64)
    if reward.shape == (mdp.n_states,):
        return np.broadcast_to(reward, (mdp.n_actions, mdp.n_states))
    if reward.shape == (mdp.n_states, mdp.n_actions):
        return reward.T
    raise InvalidInputError(
        f"reward must be ({mdp.n_states},) or ({mdp.n_states}, {mdp.n_actions}), got {reward.shape}"
    )


class _Dynamics:
    """Transition arrays transposed to action-major ``(K, A, S)`` for contiguous reductions,
    plus work buffers reused across time steps (fresh arrays cost page faults)."""

    # Shifted log-weights are clipped here before exp: exp(-700) is still a normal float64
    # (exp(-80) a normal float32), while exp of -inf or of anything that underflows takes
    # numpy's slow path (5-50x slower). Moves that unlikely are then zeroed or ~1e-304.
    LOG_FLOOR = {np.dtype(np.float64): -700.0, np.dtype(np.float32): -80.0}
    MASKED = -1e30  # added to the Q of invalid moves: below any valid Q, and finite

    def __init__(self, mdp: TabularMDP, dtype: np.dtype = np.float64) -> None:
        self.dtype = np.dtype(dtype)
        if self.dtype not in self.LOG_FLOOR:
            raise InvalidInputError(f"dtype must be float64 or float32, got {dtype}")
        self.floor = self.LOG_FLOOR[self.dtype]
        self.deterministic = mdp.is_deterministic
        self.next = np.ascontiguousarray(np.moveaxis(mdp.transition_next, 2, 0).transpose(0, 2, 1))
        self.prob = np.ascontiguousarray(np.moveaxis(mdp.transition_prob, 2, 0).transpose(0, 2, 1))
        self.absorbing = mdp.absorbing
        self.act = np.ascontiguousarray(mdp.valid.T & ~self.absorbing)  # (A, S) moves allowed
        self.act_f = self.act.astype(self.dtype)
        self.penalty = np.where(self.act, 0.0, self.MASKED).astype(self.dtype)
        self.absorbing_idx = np.flatnonzero(self.absorbing)
        # float32's exp is fast at -1e30 (exactly 0), so only valid moves are clipped there and
        # masked ones stay exact zeros; float64's is slow at -1e30, so it clips all and re-zeros.
        self.zero_masked = self.dtype == np.float64
        self.clip = (
            self.dtype.type(self.floor)
            if self.zero_masked
            else np.where(self.act, self.floor, self.MASKED).astype(self.dtype)
        )
        self.n_states = mdp.n_states
        self._buf = np.empty(self.act.shape, dtype=self.dtype)

    def inflow(self) -> sparse.csr_matrix:
        """``(S, A·S)`` matrix ``M[s', a·S + s] = P(s' | s, a)``: one forward step of the
        state-action mass ``d (A, S)`` is ``M @ d.ravel()`` (a CSR product: a row gathers its
        few predecessors, about twice as fast as scattering with ``np.bincount``)."""
        K, A, S = self.next.shape
        cols = np.broadcast_to(np.arange(A * S).reshape(A, S), (K, A, S))
        return sparse.csr_matrix(
            (self.prob.reshape(-1), (self.next.reshape(-1), cols.reshape(-1))),
            shape=(S, A * S),
            dtype=self.dtype,
        )

    def continuation(self, V: np.ndarray, causal: bool, out: np.ndarray) -> np.ndarray:
        """``(A, S)``: E_{s'} V(s') (causal, MCE) or log E_{s'} exp V(s') (plain, Ziebart 2008)."""
        # The MDP validated every index into [0, S): mode="wrap" never wraps, it only skips the
        # bounds check that makes the default mode about twice as slow.
        if self.deterministic:
            return np.take(V, self.next[0], out=out, mode="wrap")
        Vn = np.take(V, self.next, mode="wrap")  # (K, A, S)
        if causal:
            return np.einsum("kas,kas->as", self.prob, Vn, out=out, casting="same_kind")
        m = Vn.max(axis=0)
        np.einsum("kas,kas->as", self.prob, np.exp(Vn - m), out=out, casting="same_kind")
        with np.errstate(divide="ignore"):
            return np.add(np.log(out, out=out), m, out=out)

    def backup(
        self,
        r_masked: np.ndarray,
        V_next: np.ndarray,
        gamma: float,
        causal: bool,
        policy_out: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """One soft Bellman backup: ``V (S,)`` and ``Q (A, S)``; the policy into ``policy_out``.

        ``r_masked`` is the ``(A, S)`` reward plus `penalty` (invalid moves pushed to -1e30).
        """
        Q = self.continuation(V_next, causal, self._buf)
        if gamma != 1.0:
            Q *= gamma
        Q += r_masked
        m = Q.max(axis=0)
        m[self.absorbing_idx] = 0.0  # no valid move there: every x below is about -1e30
        x = np.subtract(Q, m, out=policy_out)
        np.maximum(x, self.clip, out=x)
        np.exp(x, out=x)
        if self.zero_masked:
            x *= self.act_f  # exact zeros for invalid moves and absorbing states
        Z = x.sum(axis=0)
        Z[self.absorbing_idx] = 1.0
        x /= Z
        V = np.log(Z, out=Z)
        V += m
        V[self.absorbing_idx] = 0.0  # goals absorb: no move, no reward, no entropy
        return V, Q


def soft_value_iteration(
    mdp: TabularMDP,
    reward: np.ndarray,
    *,
    horizon: int | None,
    gamma: float = 1.0,
    causal: bool = True,
    keep_q: bool = True,
    tol: float = 1e-10,
    max_iter: int = 100_000,
    dtype: type = np.float64,
) -> SoftValues:
    """Soft (log-sum-exp) Bellman backups, the backward pass of MaxEnt IRL.

    ``Q_t(s, a) = r(s, a) + gamma * E_{s'} V_{t+1}(s')`` (causal) or
    ``r(s, a) + gamma * log E_{s'} exp V_{t+1}(s')`` (plain), ``V_t(s) = log Σ_a exp Q_t(s, a)``
    over valid moves, ``V_horizon = 0``, ``policy_t(a|s) = exp(Q_t(s, a) - V_t(s))``. With
    deterministic transitions the two variants coincide.

    Args:
        mdp: the MDP.
        reward: ``(S,)`` r(s) or ``(S, A)`` r(s, a).
        horizon: number of time steps ``T``; ``None`` = infinite horizon (needs ``gamma < 1``),
            iterated until ``max_s |ΔV| <= tol``.
        gamma: discount factor.
        causal: maximum causal entropy (Ziebart 2010) instead of Ziebart 2008's backup.
        keep_q: return ``Q`` (set False to save ``T·S·A`` floats).
        tol, max_iter: convergence of the infinite-horizon variant.
        dtype: ``np.float64`` (default) or ``np.float32`` (half the memory traffic, for big
            worlds; probabilities below ``exp(-80)`` are then rounded up or to zero).

    Returns:
        `SoftValues` ``(V (T, S), Q (T, S, A), policy (T, S, A))``, or ``(S,)``, ``(S, A)``,
        ``(S, A)`` for ``horizon=None``.

    Raises:
        InvalidInputError: bad reward shape, horizon or gamma.
        DivergenceError: non-finite values.
    """
    if not 0.0 < gamma <= 1.0:
        raise InvalidInputError(f"gamma must lie in (0, 1], got {gamma}")
    dyn, r = _Dynamics(mdp, dtype), _reward_as(mdp, reward).astype(dtype, copy=False)
    if horizon is None:
        return _stationary(dyn, r, gamma, causal, tol, max_iter)
    if int(horizon) < 1:
        raise InvalidInputError(f"horizon must be a positive integer, got {horizon}")
    T, S, A = int(horizon), mdp.n_states, mdp.n_actions
    r_masked = r + dyn.penalty
    V = np.zeros((T + 1, S), dtype=dyn.dtype)
    Q_all = np.empty((T, A, S), dtype=dyn.dtype) if keep_q else None
    policy = np.empty((T, A, S), dtype=dyn.dtype)
    for t in range(T - 1, -1, -1):  # backward in time
        V[t], Q = dyn.backup(r_masked, V[t + 1], gamma, causal, policy[t])
        if Q_all is not None:
            np.copyto(Q_all[t], np.where(dyn.act, Q, -np.inf))
    if not np.isfinite(V).all():
        raise DivergenceError("soft value iteration produced a non-finite V (reward too large?)")
    Q_out = None if Q_all is None else Q_all.transpose(0, 2, 1)
    return SoftValues(V[:T], Q_out, policy.transpose(0, 2, 1))


def _stationary(
    dyn: _Dynamics, r: np.ndarray, gamma: float, causal: bool, tol: float, max_iter: int
) -> SoftValues:
    if gamma >= 1.0:
        raise InvalidInputError("an infinite horizon (horizon=None) needs gamma < 1")
    V = np.zeros(dyn.n_states, dtype=dyn.dtype)
    r_masked = r + dyn.penalty
    policy = np.empty_like(r_masked)
    for _ in range(max_iter):
        V_new, _ = dyn.backup(r_masked, V, gamma, causal, policy)
        delta = np.max(np.abs(V_new - V))  # the max over states, not any one state
        V = V_new
        if not np.isfinite(delta):
            raise DivergenceError("soft value iteration diverged (non-finite V)")
        if delta <= tol:
            break
    V, Q = dyn.backup(r_masked, V, gamma, causal, policy)
    return SoftValues(V, np.where(dyn.act, Q, -np.inf).T, policy.T)


def most_likely_paths(
    mdp: TabularMDP, policy: np.ndarray, starts: np.ndarray
) -> tuple[list[np.ndarray], np.ndarray]:
    """The most likely state path of a time-varying policy from each start (Viterbi).

    Maximises ``Σ_t log π_t(a_t | s_t)`` over paths that reach a terminal (goal) state within
    the policy's ``T`` steps: ``B_T(s) = −inf`` off the goal, ``B_t(goal) = 0``,
    ``B_t(s) = max_a log π_t(a|s) + B_{t+1}(s'(s, a))``; vectorised over states, looped over time.

    Args:
        mdp: a deterministic MDP (``slip = 0``).
        policy: ``(T, S, A)`` from `soft_value_iteration`.
        starts: ``(N,)`` start state indices.

    Returns:
        ``(paths, log_probs)``: one ``(L+1,)`` state array per start (start first, goal last)
        and ``(N,)`` their log-probabilities; ``-inf`` (path ``[start]``) when no goal is
        reachable within ``T`` steps.
    """
    if not mdp.is_deterministic:
        raise InvalidInputError("most_likely_paths needs deterministic transitions (slip = 0)")
    policy = np.asarray(policy)
    T = policy.shape[0]
    best = np.where(mdp.terminal, 0.0, -np.inf)
    choice = np.empty((T, mdp.n_states), dtype=np.int64)
    with np.errstate(divide="ignore"):
        for t in range(T - 1, -1, -1):  # backward in time
            q = np.log(policy[t].astype(np.float64)) + best[mdp.next_state]  # (S, A)
            choice[t] = q.argmax(axis=1)
            best = np.where(mdp.terminal, 0.0, q.max(axis=1))
    paths = []
    for s0 in np.asarray(starts, dtype=np.int64):
        path, s = [int(s0)], int(s0)
        if np.isfinite(best[s]):
            for t in range(T):  # loop over time only
                if mdp.terminal[s]:
                    break
                s = int(mdp.next_state[s, choice[t, s]])
                path.append(s)
        paths.append(np.array(path, dtype=np.int64))
    return paths, best[np.asarray(starts, dtype=np.int64)]


def expected_svf(
    mdp: TabularMDP,
    policy: np.ndarray,
    *,
    start_dist: np.ndarray | None = None,
    horizon: int | None = None,
    gamma: float = 1.0,
    tol: float = 1e-12,
    max_steps: int = 100_000,
) -> Visitation:
    """Forward pass: expected discounted visitation ``Σ_t gamma^t P(s_t = s[, a_t = a])``.

    Args:
        mdp: the MDP; its transitions (with slip) move the mass.
        policy: ``(T, S, A)`` time-varying or ``(S, A)`` stationary action probabilities;
            the mass is propagated and summed in float32 for a float32 policy, else float64.
        start_dist: ``(S,)`` start mass (default ``mdp.start_dist``).
        horizon: number of steps; defaults to ``T`` for a time-varying policy. For a stationary
            policy ``None`` runs until ``gamma^t`` × mass ``<= tol`` (needs ``gamma < 1``).
        gamma: discount factor.

    Returns:
        `Visitation` with ``state (S,)`` and ``state_action (S, A)``.
    """
    policy = np.asarray(policy)
    dtype = np.dtype(np.float32 if policy.dtype == np.float32 else np.float64)
    dyn = _Dynamics(mdp, dtype)
    D = np.array(mdp.start_dist if start_dist is None else start_dist, dtype=dtype)
    if D.shape != (mdp.n_states,):
        raise InvalidInputError(f"start_dist must be ({mdp.n_states},), got {D.shape}")
    timed = policy.ndim == 3
    if horizon is None:
        if timed:
            horizon = policy.shape[0]
        elif gamma >= 1.0:
            raise InvalidInputError("a stationary policy with horizon=None needs gamma < 1")
    steps = max_steps if horizon is None else int(horizon)
    if timed and steps > policy.shape[0]:
        raise InvalidInputError(f"horizon {steps} exceeds the policy's {policy.shape[0]} steps")
    acc_s = np.zeros(mdp.n_states, dtype=dtype)
    acc_sa = np.zeros((mdp.n_actions, mdp.n_states), dtype=dtype)
    total, weight = D.sum(), 1.0
    inflow = dyn.inflow()
    stay = np.flatnonzero(dyn.absorbing)
    d_sa = np.empty((mdp.n_actions, mdp.n_states), dtype=dtype)
    for t in range(steps):  # loop over time only; states are vectorised
        pi = (policy[t] if timed else policy).T  # (A, S)
        np.multiply(pi, D, out=d_sa)  # mass taking each move
        if weight == 1.0:
            acc_s += D
            acc_sa += d_sa
        else:
            acc_s += weight * D
            acc_sa += weight * d_sa
        D_next = inflow @ d_sa.reshape(-1)  # Σ_{s,a} P(s'|s,a) d(s,a)
        D_next[stay] += D[stay]  # absorbed mass stays put
        D, weight = D_next, weight * gamma
        if horizon is None and weight * total <= tol:
            break
    return Visitation(acc_s, acc_sa.T)
