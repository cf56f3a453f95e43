"""Tabular Maximum-Entropy IRL: soft value iteration, visitation frequencies, feature expectations.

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

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from scipy import sparse

from irltp_lite.errors import DivergenceError, InvalidInputError
from irltp_lite.geo.mdp import TabularMDP

if TYPE_CHECKING:
    from irltp_lite.infra.training_log import ScalarLogger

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


def expert_visitation(
    n_states: int, n_actions: int, trajectories: Sequence[Trajectory], *, gamma: float = 1.0
) -> np.ndarray:
    """Discounted state-action counts ``(S, A)`` of the demonstrations (moves only, no goal)."""
    counts = np.zeros(n_states * n_actions)
    for states, actions in trajectories:
        states, actions = np.asarray(states), np.asarray(actions)
        w = gamma ** np.arange(len(actions))
        np.add.at(counts, states[: len(actions)] * n_actions + actions, w)
    return counts.reshape(n_states, n_actions)


def _feature_rows(features: np.ndarray, sa_counts: np.ndarray) -> np.ndarray:
    """``Σ_{s,a} counts[s, a] φ(s[, a])`` for ``(S, F)`` or ``(S, A, G)`` features."""
    features = np.asarray(features)
    if features.ndim == 2:
        return sa_counts.sum(axis=1) @ features
    return np.einsum("sa,sag->g", sa_counts, features)


def feature_expectation_from_trajectories(
    features: np.ndarray, trajectories: Sequence[Trajectory], *, gamma: float = 1.0
) -> np.ndarray:
    """μ_E of Eq. 6: ``(1/N) Σ_i Σ_t gamma^t φ(s_t[, a_t])`` over the moves of N demonstrations.

    Args:
        features: ``(S, F)`` state or ``(S, A, G)`` state-action features.
        trajectories: N pairs ``(states (L+1,), actions (L,))``.
    """
    features = np.asarray(features)
    n_actions = (
        features.shape[1]
        if features.ndim == 3
        else 1 + max((int(np.max(a, initial=0)) for _, a in trajectories), default=0)
    )
    counts = expert_visitation(features.shape[0], n_actions, trajectories, gamma=gamma)
    return _feature_rows(features, counts) / max(len(trajectories), 1)


def feature_expectation_from_policy(
    mdp: TabularMDP,
    policy: np.ndarray,
    features: np.ndarray,
    *,
    start_dist: np.ndarray | None = None,
    horizon: int | None = None,
    gamma: float = 1.0,
) -> np.ndarray:
    """μ_π of Eq. 7 in expectation: ``Σ_{s,a} D_π(s, a) φ(s[, a])`` per unit of start mass."""
    visits = expected_svf(mdp, policy, start_dist=start_dist, horizon=horizon, gamma=gamma)
    mass = float(np.sum(mdp.start_dist if start_dist is None else start_dist))
    return _feature_rows(features, visits.state_action) / max(mass, 1e-300)


def log_likelihood(
    policy: np.ndarray, trajectories: Sequence[Trajectory], *, gamma: float = 1.0
) -> np.ndarray:
    """Per-trajectory ``Σ_t gamma^t log policy_t(a_t | s_t)`` ``(N,)`` of the demonstrations.

    Under the MaxEnt policy with deterministic transitions this is Eq. 9's log p(τ); its
    gradient wrt the reward is ``counts_E - D_π`` (Eq. 10).
    """
    policy = np.asarray(policy)
    out = np.empty(len(trajectories))
    for i, (states, actions) in enumerate(trajectories):
        steps = np.arange(len(actions))
        p = (
            policy[steps, states[: len(actions)], actions]
            if policy.ndim == 3
            else policy[states[: len(actions)], actions]
        )
        with np.errstate(divide="ignore"):
            out[i] = np.sum(gamma**steps * np.log(p))
    return out


def start_distribution(n_states: int, trajectories: Sequence[Trajectory]) -> np.ndarray:
    """Empirical start mass ``(S,)``: one unit on each demonstration's first state."""
    return np.bincount([int(s[0]) for s, _ in trajectories], minlength=n_states).astype(float)


# --- learning one shared reward over many scenario MDPs ---------------------------------------


def compact_features(features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distinct feature rows: ``table (U, G)`` and ``index`` ``(S,)`` or ``(S, A)`` into it.

    Rewards and gradients are then computed on the U distinct rows only
    (``r = (table @ theta)[index]``, ``grad = table.T @ bincount(index, ∂L/∂r)``).
    """
    features = np.asarray(features, dtype=np.float64)
    if features.ndim not in (2, 3):
        raise InvalidInputError(f"features must be (S, F) or (S, A, G), got {features.shape}")
    rows = np.ascontiguousarray(features.reshape(-1, features.shape[-1]))
    table, inverse = _unique_rows(rows)
    return table, inverse.reshape(features.shape[:-1])


def _unique_rows(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distinct rows in first-seen order and the inverse index (a hash on the row bytes:
    ``np.unique(axis=0)`` sorts a void dtype and is ~20x slower here)."""
    lookup: dict[bytes, int] = {}
    inverse = np.fromiter(
        (lookup.setdefault(row.tobytes(), len(lookup)) for row in rows),
        dtype=np.int64,
        count=len(rows),
    )
    first = np.full(len(lookup), -1, dtype=np.int64)
    first[inverse[::-1]] = np.arange(len(rows) - 1, -1, -1)
    return rows[first], inverse


class IrlProblem(NamedTuple):
    """Demonstrations on (a stack of) MDPs, ready for MaxEnt IRL.

    Attributes:
        mdp: the (stacked) MDP.
        table: ``(U, G)`` distinct feature rows; ``index``: ``(S,)`` or ``(S, A)`` into ``table``.
        start: ``(S,)`` start mass (one unit per demonstration).
        steps: ``(t, s, a, w)`` arrays ``(n,)``: every demonstrated move with its time step and
            weight (1 per move of a trajectory, or an occupancy mass).
    """

    mdp: TabularMDP
    table: np.ndarray
    index: np.ndarray
    start: np.ndarray
    steps: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]

    @property
    def n_trajectories(self) -> float:
        """N: the start mass (the number of demonstrations)."""
        return float(self.start.sum())

    @property
    def n_steps(self) -> float:
        """Number of demonstrated moves (total weight)."""
        return float(self.steps[3].sum())

    @property
    def state_only(self) -> bool:
        return self.index.ndim == 1

    def reward(self, row_reward: np.ndarray) -> np.ndarray:
        """``(S,)`` or ``(S, A)`` reward from one value per distinct feature row ``(U,)``."""
        return np.asarray(row_reward, dtype=np.float64)[self.index]


def _stack_features(
    mdps: Sequence[TabularMDP],
    features: Sequence[np.ndarray | tuple[np.ndarray, np.ndarray]] | None,
    kind: str,
) -> tuple[np.ndarray, np.ndarray]:
    if features is None:
        attr = "state_features" if kind == "state" else "state_action_features"
        features = [getattr(m, attr) for m in mdps]
        if any(f is None for f in features):
            raise InvalidInputError(f"an MDP has no {attr}; pass features=")
    if len(features) != len(mdps):
        raise InvalidInputError(f"{len(mdps)} MDPs but {len(features)} feature arrays")
    compact = [f if isinstance(f, tuple) else compact_features(f) for f in features]
    row_offsets = np.concatenate([[0], np.cumsum([len(t) for t, _ in compact])])
    table, inverse = _unique_rows(
        np.ascontiguousarray(np.concatenate([np.asarray(t, dtype=np.float64) for t, _ in compact]))
    )
    index = np.concatenate(
        [inverse[np.asarray(i) + o] for (_, i), o in zip(compact, row_offsets, strict=False)]
    )
    return table, index


def build_problem(
    mdps: TabularMDP | Sequence[TabularMDP],
    trajectories: Sequence[Trajectory] | Sequence[Sequence[Trajectory]],
    *,
    features: Sequence[np.ndarray | tuple[np.ndarray, np.ndarray]] | None = None,
    kind: str = "state_action",
) -> IrlProblem:
    """Stack MDPs (each case its own obstacles and goal) and their demonstrations.

    Args:
        mdps: one MDP, or one per scenario.
        trajectories: for one MDP, a list of ``(states (L+1,), actions (L,))``; for many, one
            list per MDP (local state indices). Lengths may differ: the goal absorbs.
        features: optional per-MDP features ``(S, F)`` / ``(S, A, G)`` or their
            `compact_features`; default each MDP's ``state_action_features`` (``kind
            ="state_action"``) or ``state_features`` (``kind="state"``).
        kind: which default features to use.
    """
    from irltp_lite.geo.mdp import stack_mdps

    if isinstance(mdps, TabularMDP):
        mdps, trajectories = [mdps], [trajectories]  # type: ignore[list-item]
    if len(trajectories) != len(mdps):
        raise InvalidInputError(f"{len(mdps)} MDPs but {len(trajectories)} trajectory lists")
    table, index = _stack_features(mdps, features, kind)
    stacked, offsets = stack_mdps(mdps)
    trajs = [
        (np.asarray(s) + o, np.asarray(a))
        for group, o in zip(trajectories, offsets, strict=False)
        for s, a in group
    ]
    if not trajs:
        raise InvalidInputError("no demonstrations given")
    t = np.concatenate([np.arange(len(a)) for _, a in trajs]).astype(np.int64)
    s = np.concatenate([st[: len(a)] for st, a in trajs]).astype(np.int64)
    a = np.concatenate([a for _, a in trajs]).astype(np.int64)
    if not stacked.valid[s, a].all() or stacked.absorbing[s].any():
        raise InvalidInputError("a demonstration takes an invalid move or moves from the goal")
    start = start_distribution(stacked.n_states, trajs)
    return IrlProblem(stacked, table, index, start, (t, s, a, np.ones(len(t))))


def problem_from_occupancy(
    mdp: TabularMDP,
    occupancy: np.ndarray,
    *,
    features: np.ndarray | None = None,
    kind: str = "state_action",
) -> IrlProblem:
    """An IRL problem whose "demonstrations" are an exact time-resolved occupancy.

    Args:
        mdp: the MDP.
        occupancy: ``(T, S, A)`` expected number of times the expert takes ``a`` in ``s`` at
            step ``t`` (e.g. ``policy * P(s_t = s)`` from a known reward).
        features: ``(S, F)`` or ``(S, A, G)``; default the MDP's.
    """
    occupancy = np.asarray(occupancy, dtype=np.float64)
    table, index = _stack_features([mdp], None if features is None else [features], kind)
    t, s, a = np.nonzero(occupancy > 0)
    return IrlProblem(mdp, table, index, occupancy[0].sum(axis=1), (t, s, a, occupancy[t, s, a]))


class Evaluation(NamedTuple):
    """Negative log-likelihood of the demonstrations and the policy's visitation."""

    nll: float  # per demonstration (Eq. 9, negated, / N)
    visitation: np.ndarray  # (S, A) expected state-action visits, summed over the N starts
    policy: np.ndarray  # (T, S, A)


def evaluate_reward(
    problem: IrlProblem,
    reward: np.ndarray,
    *,
    horizon: int,
    gamma: float = 1.0,
    causal: bool = True,
    precision: str = "float64",
) -> Evaluation:
    """Backward pass, forward pass and the demonstrations' NLL under one reward ``(S[, A])``.

    ``precision="float32"`` runs both passes in float32 (about half the time on big worlds; the
    NLL is still summed in float64).
    """
    t, s, a, w = problem.steps
    if t.max(initial=0) >= horizon:
        raise InvalidInputError(f"a demonstration has {t.max() + 1} moves > horizon {horizon}")
    soft = soft_value_iteration(
        problem.mdp,
        reward,
        horizon=horizon,
        gamma=gamma,
        causal=causal,
        keep_q=False,
        dtype=precision_dtype(precision),
    )
    visits = expected_svf(
        problem.mdp, soft.policy, start_dist=problem.start, horizon=horizon, gamma=gamma
    )
    with np.errstate(divide="ignore"):
        logp = np.log(soft.policy[t, s, a].astype(np.float64))
    nll = -float(np.sum(w * gamma**t * logp)) / problem.n_trajectories
    if not np.isfinite(nll):
        raise DivergenceError(f"non-finite negative log-likelihood {nll}")
    return Evaluation(nll, visits.state_action, soft.policy)


def precision_dtype(name: str, what: str = "precision") -> type:
    """``"float64"`` or ``"float32"`` as a numpy type; anything else names ``what`` in the error."""
    if name not in ("float64", "float32"):
        raise InvalidInputError(f"{what} must be 'float64' or 'float32', got {name!r}")
    return np.float64 if name == "float64" else np.float32


def row_gradient(problem: IrlProblem, dnll_dreward: np.ndarray) -> np.ndarray:
    """Sum ``∂L/∂r(s[, a])`` ``(S, A)`` onto the distinct feature rows ``(U,)``."""
    grad = dnll_dreward.sum(axis=1) if problem.state_only else dnll_dreward
    return np.bincount(
        problem.index.reshape(-1), weights=grad.reshape(-1), minlength=len(problem.table)
    )


def expert_weights(problem: IrlProblem, gamma: float = 1.0) -> np.ndarray:
    """``(S, A)`` discounted demonstration counts (``gamma**t`` per move)."""
    t, s, a, w = problem.steps
    S, A = problem.mdp.n_states, problem.mdp.n_actions
    return np.bincount(s * A + a, weights=w * gamma**t, minlength=S * A).reshape(S, A)


def linear_objective(
    problem: IrlProblem,
    theta: np.ndarray,
    *,
    horizon: int,
    gamma: float = 1.0,
    causal: bool = True,
    precision: str = "float64",
) -> tuple[float, np.ndarray, np.ndarray]:
    """NLL per demonstration of the linear reward ``φ · θ`` and its gradient ``μ_π − μ_E``.

    Returns:
        ``(nll, grad (G,), mu_gap (G,))`` with ``mu_gap = μ_E − μ_π`` (Eq. 10), both μ per
        demonstration (Eq. 6–7) and summed over all stacked scenario MDPs.
    """
    ev = evaluate_reward(
        problem,
        (problem.table @ theta)[problem.index],
        horizon=horizon,
        gamma=gamma,
        causal=causal,
        precision=precision,
    )
    diff = ev.visitation - expert_weights(problem, gamma)  # D_π − D_E per (s, a)
    grad = problem.table.T @ row_gradient(problem, diff) / problem.n_trajectories
    return ev.nll, grad, -grad


@dataclass(frozen=True)
class MaxEntConfig:
    """Hyper-parameters of tabular MaxEnt IRL."""

    horizon: int = 26
    """Time steps T of the finite-horizon MDP (≥ the longest demonstration; absorbing goal)."""
    gamma: float = 1.0
    """Discount factor (1 = the plain likelihood of Eq. 9)."""
    causal: bool = True
    """Maximum causal entropy backup (Ziebart 2010); False = Ziebart 2008."""
    iterations: int = 200
    """Maximum number of gradient steps."""
    tol: float = 1e-3
    """Stop when ``‖μ_E − μ_π‖₂ ≤ tol`` (per demonstration)."""
    l2: float = 0.0
    """L2 penalty on θ (adds ``l2 · θ`` to the gradient)."""
    optimizer: str = "adam"
    """``"adam"``, ``"sgd"``, ``"eg"`` (see `irltp_lite.irl.optim`) or ``"lbfgs"`` (scipy's
    L-BFGS-B on the convex NLL + ``l2/2 ‖θ‖²``; ``lr`` unused, ``tol`` bounds the gradient)."""
    lr: float = 0.1
    """Step size."""
    patience: int | None = None
    """With a validation problem: stop after this many iterations without a better held-out
    NLL and return the best θ (None = no early stopping)."""
    precision: str = "float64"
    """``"float64"`` or ``"float32"`` for the backward and forward passes (float32: about half
    the time and memory on big worlds)."""

    def __post_init__(self) -> None:  # bad hyper-parameters fail here, naming the field
        if not (np.isfinite(self.lr) and self.lr > 0):
            raise InvalidInputError(
                f"MaxEntConfig.lr must be a positive finite number, got {self.lr!r}"
            )
        for name in ("iterations", "tol", "l2"):
            if not getattr(self, name) >= 0:
                raise InvalidInputError(
                    f"MaxEntConfig.{name} must be >= 0, got {getattr(self, name)!r}"
                )
        precision_dtype(self.precision, "MaxEntConfig.precision")


@dataclass(frozen=True)
class MaxEntResult:
    """Learned linear reward ``r = φ · θ`` and the per-iteration history."""

    theta: np.ndarray  # (G,)
    history: dict[str, list[float]]  # nll, nll_per_step, grad_norm, mu_gap[, val_nll_per_step]
    converged: bool
    iterations: int


def maxent_irl(
    problem: IrlProblem,
    *,
    config: MaxEntConfig = MaxEntConfig(),
    optimizer: object | None = None,
    theta0: np.ndarray | None = None,
    validation: IrlProblem | None = None,
    progress: bool = False,
    logger: ScalarLogger | None = None,
) -> MaxEntResult:
    """Tabular MaxEnt IRL with a linear reward ``r(s[, a]) = φ(s[, a]) · θ`` (Eq. 6–10).

    Each iteration: soft value iteration under the current reward, the forward pass from the
    demonstrations' starts, then a step along ``μ_E − μ_π`` (the NLL gradient with the sign
    flipped, summed over all stacked scenario MDPs).

    Args:
        problem: from `build_problem`.
        config: `MaxEntConfig`.
        optimizer: an object with ``step(theta, grad)``; default from ``config``.
        theta0: initial θ ``(G,)`` (default zeros, ones for exponentiated gradient).
        validation: optional held-out problem whose per-step NLL is logged each iteration.
        progress: show a tqdm bar.
        logger: a `training_log.ScalarLogger`: each iteration's ``nll_per_step``,
            ``grad_norm``, ``mu_gap`` (and ``val_nll_per_step``).
    """
    from irltp_lite.irl.optim import make_optimizer

    if config.optimizer == "lbfgs" and optimizer is None:
        return _maxent_lbfgs(problem, config, theta0, validation, logger)
    opt = optimizer or make_optimizer(config.optimizer, config.lr)
    G = problem.table.shape[1]
    default = np.ones(G) if config.optimizer == "eg" and optimizer is None else np.zeros(G)
    theta = np.array(default if theta0 is None else theta0, dtype=np.float64)
    history: dict[str, list[float]] = {
        k: [] for k in ("nll", "nll_per_step", "grad_norm", "mu_gap")
    }
    if validation is not None:
        history["val_nll_per_step"] = []
    kw = dict(
        horizon=config.horizon,
        gamma=config.gamma,
        causal=config.causal,
        precision=config.precision,
    )
    converged, it, stale, best = False, 0, 0, (np.inf, theta.copy())
    bar = progress_bar(config.iterations, progress, "maxent")
    for it in range(1, config.iterations + 1):
        nll, grad, gap = linear_objective(problem, theta, **kw)  # Eq. 10: ∇_θ L = μ_E − μ_π
        grad = grad + config.l2 * theta
        history["nll"].append(nll)
        history["nll_per_step"].append(nll * problem.n_trajectories / problem.n_steps)
        history["grad_norm"].append(float(np.linalg.norm(grad)))
        history["mu_gap"].append(float(np.linalg.norm(gap)))
        if validation is not None:
            val = evaluate_reward(validation, (validation.table @ theta)[validation.index], **kw)
            score = val.nll * validation.n_trajectories / validation.n_steps
            history["val_nll_per_step"].append(score)
            if score < best[0]:
                best, stale = (score, theta.copy()), 0
            else:
                stale += 1
        if logger is not None:
            logger.log(it, {k: v[-1] for k, v in history.items() if k != "nll"})
        bar.update(1)
        bar.set_postfix(
            nll=f"{history['nll_per_step'][-1]:.4f}", gap=f"{history['mu_gap'][-1]:.2e}"
        )
        if history["mu_gap"][-1] <= config.tol:
            converged = True
            break
        if config.patience is not None and stale >= config.patience:
            break
        theta = opt.step(theta, grad)  # type: ignore[attr-defined]
        if not np.isfinite(theta).all():
            raise DivergenceError(f"reward parameters became non-finite at iteration {it}")
    bar.close()
    if config.patience is not None and validation is not None:
        theta = best[1]
    return MaxEntResult(theta, history, converged, it)


def _maxent_lbfgs(
    problem: IrlProblem,
    config: MaxEntConfig,
    theta0: np.ndarray | None,
    validation: IrlProblem | None,
    logger: ScalarLogger | None = None,
) -> MaxEntResult:
    """`maxent_irl` with L-BFGS-B: the linear-reward NLL is convex in θ (Eq. 9), so a
    quasi-Newton method reaches its (L2-regularised) optimum in few passes. With a validation
    problem and ``patience``, iterations stop once the held-out NLL stopped improving and the
    best θ is returned. ``logger`` gets the scalars of the start (step 0) and of every
    iteration."""
    from scipy.optimize import minimize

    kw = dict(
        horizon=config.horizon,
        gamma=config.gamma,
        causal=config.causal,
        precision=config.precision,
    )
    keys = ("nll", "nll_per_step", "grad_norm", "mu_gap")
    history: dict[str, list[float]] = {k: [] for k in keys}
    if validation is not None:
        history["val_nll_per_step"] = []
    last: dict[str, object] = {}
    state = {"best": np.inf, "theta": None, "stale": 0}

    def objective(theta: np.ndarray) -> tuple[float, np.ndarray]:
        nll, grad, gap = linear_objective(problem, theta, **kw)  # Eq. 10: ∇_θ L = μ_E − μ_π
        grad = grad + config.l2 * theta
        last.update(theta=theta.copy(), nll=nll, grad=grad, gap=gap)
        return nll + 0.5 * config.l2 * float(theta @ theta), grad

    def record(theta: np.ndarray) -> None:
        if not np.array_equal(last.get("theta"), theta):
            objective(theta)
        nll = float(last["nll"])  # type: ignore[arg-type]
        history["nll"].append(nll)
        history["nll_per_step"].append(nll * problem.n_trajectories / problem.n_steps)
        history["grad_norm"].append(float(np.linalg.norm(last["grad"])))  # type: ignore[arg-type]
        history["mu_gap"].append(float(np.linalg.norm(last["gap"])))  # type: ignore[arg-type]
        if validation is not None:
            val = evaluate_reward(validation, (validation.table @ theta)[validation.index], **kw)
            history["val_nll_per_step"].append(
                val.nll * validation.n_trajectories / validation.n_steps
            )
        if logger is not None:
            step = len(history["nll"]) - 1
            logger.log(step, {k: v[-1] for k, v in history.items() if k != "nll"})
        if validation is None:
            return
        score = history["val_nll_per_step"][-1]
        if score < state["best"]:
            state.update(best=score, theta=theta.copy(), stale=0)
        else:
            state["stale"] += 1  # type: ignore[operator]
        if config.patience is not None and state["stale"] >= config.patience:
            raise StopIteration

    G = problem.table.shape[1]
    theta = np.zeros(G) if theta0 is None else np.array(theta0, dtype=np.float64)
    record(theta)
    res = minimize(
        objective,
        theta,
        jac=True,
        method="L-BFGS-B",
        callback=record,
        options=dict(maxiter=max(config.iterations, 1), gtol=config.tol),
    )
    theta = res.x if state["theta"] is None or config.patience is None else state["theta"]
    if not np.isfinite(theta).all():
        raise DivergenceError("reward parameters became non-finite (L-BFGS)")
    converged = bool(res.success) and history["grad_norm"][-1] <= config.tol
    return MaxEntResult(np.asarray(theta), history, converged, int(res.nit))


def progress_bar(total: int, enabled: bool, desc: str):  # noqa: ANN202
    """A tqdm bar over ``total`` iterations (disabled unless ``enabled``; gone when done)."""
    from tqdm.auto import tqdm

    return tqdm(total=total, disable=not enabled, desc=desc, leave=False)
