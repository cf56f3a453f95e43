"""Exercise 3 checker: soft value iteration in log space, the MaxEnt IRL backward pass
(Ziebart et al. 2008/2010, IRL-TP §3.2, the policy behind Eq. 8–9).

The reference is `irltp_lite.irl.maxent.soft_value_iteration` (finite horizon, γ = 1,
deterministic moves, state reward r(s)) on random small hex MDPs, then on rewards large enough to
overflow an exp-space implementation. Known mistakes (hard max, exp space,
z-scored V, R(s) vs R(s')) are recognised and named.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numpy as np

from irltp_lite.exercises.core import ExerciseFailed
from irltp_lite.exercises.svf import random_mdp
from irltp_lite.geo.mdp import TabularMDP
from irltp_lite.irl.maxent import soft_value_iteration

TOL = dict(rtol=1e-6, atol=1e-8)


def _call(
    fn: Callable, mdp: TabularMDP, reward: np.ndarray, horizon: int
) -> tuple[np.ndarray, np.ndarray]:
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        out = fn(
            mdp.next_state.copy(), mdp.valid.copy(), mdp.absorbing.copy(), reward.copy(), horizon
        )
    if not (isinstance(out, tuple | list) and len(out) == 2):
        raise ExerciseFailed("soft_value_iteration: return the pair (V (T, S), policy (T, S, A))")
    V, policy = (np.asarray(x, dtype=np.float64) for x in out)
    T, S, A = horizon, mdp.n_states, mdp.n_actions
    if V.shape != (T, S) or policy.shape != (T, S, A):
        raise ExerciseFailed(
            f"soft_value_iteration: V must be ({T}, {S}) and policy ({T}, {S}, {A}); got "
            f"{V.shape} and {policy.shape} (index order V[t, s], policy[t, s, a])"
        )
    return V, policy


def _diagnose(
    V: np.ndarray, policy: np.ndarray, mdp: TabularMDP, reward: np.ndarray, horizon: int, case: str
) -> None:
    """Raise `ExerciseFailed` naming the mistake if (V, policy) is not the reference."""
    ref = soft_value_iteration(mdp, reward, horizon=horizon, keep_q=False)
    v_ok, pi_ok = np.allclose(V, ref.V, **TOL), np.allclose(policy, ref.policy, **TOL)
    if v_ok and pi_ok:
        return
    name = f"soft_value_iteration ({case})"
    if not (np.isfinite(V).all() and np.isfinite(policy).all()):
        raise ExerciseFailed(
            f"{name}: inf or nan in V or the policy: exp(Q) overflowed or log(0) hit; stay in "
            "log space: V = m + log Σ_a exp(Q - m) with m = max_a Q (np.logaddexp / "
            "scipy.special.logsumexp), and mask invalid moves rather than multiplying exp by 0"
        )
    free = ~mdp.absorbing
    if (
        np.abs(V[:, mdp.absorbing]).max(initial=0) > 1e-9
        or np.abs(policy[:, mdp.absorbing]).max(initial=0) > 1e-9
    ):
        raise ExerciseFailed(
            f"{name}: absorbing states (goal, dead ends) need V = 0 and an "
            "all-zero policy row: no move, no reward, no entropy there"
        )
    if np.abs(policy[:, ~mdp.valid & free[:, None]]).max(initial=0) > 1e-9:
        raise ExerciseFailed(
            f"{name}: the policy gives probability to invalid moves "
            "(valid[s, a] False): exclude them from the log-sum-exp"
        )
    if not np.allclose(policy[:, free].sum(axis=-1), 1.0, atol=1e-6):
        raise ExerciseFailed(
            f"{name}: policy rows of non-absorbing states must sum to 1: "
            "π_t(a|s) = exp(Q_t(s, a) - V_t(s))"
        )
    if np.allclose(V[::-1], ref.V, **TOL):
        raise ExerciseFailed(
            f"{name}: V is reversed in time: V[t] is the value with T - t steps "
            "left; fill it backward from V_T = 0 (t = T-1 first)"
        )
    if pi_ok:
        raise ExerciseFailed(
            f"{name}: the policy is right but V is shifted or scaled: do not "
            "normalise V (no z-scoring, no subtracting its max or mean)"
        )
    Vf = V[:, free]
    if np.allclose(Vf.mean(axis=1), 0, atol=1e-6) and np.allclose(Vf.std(axis=1), 1, atol=1e-3):
        raise ExerciseFailed(
            f"{name}: V is z-scored (mean 0, std 1 over states): that changes "
            "the policy; keep the raw soft values (no z-scoring)"
        )
    swapped = soft_value_iteration(mdp, reward[mdp.next_state], horizon=horizon, keep_q=False)
    if np.allclose(V, swapped.V, **TOL):
        raise ExerciseFailed(
            f"{name}: you paid the reward of the NEXT state r(s'); here "
            "Q_t(s, a) = r(s) + V_{t+1}(next_state[s, a]) (R(s) vs R(s'))"
        )
    if np.all(V <= ref.V + 1e-9):
        raise ExerciseFailed(
            f"{name}: V is below the soft value everywhere: V = max_a Q is hard "
            "value iteration; MaxEnt needs V = log Σ_a exp Q (log-sum-exp)"
        )
    t, s = np.unravel_index(int(np.argmax(np.abs(V - ref.V))), V.shape)
    raise ExerciseFailed(
        f"{name}: V[{t}, {s}] = {V[t, s]:.6g}, expected {ref.V[t, s]:.6g}; Q_t(s, a) = r(s) + "
        "V_{t+1}(next_state[s, a]) over valid moves, V_t = logsumexp_a Q_t, V_T = 0"
    )


def check_soft_value_iteration(fn: Callable, *, seed: int = 0, n: int = 12) -> int:
    """Compare ``fn(next_state (S, A), valid (S, A), absorbing (S,), reward (S,), horizon) ->
    (V (T, S), policy (T, S, A))`` with `irltp_lite.irl.maxent.soft_value_iteration`."""
    rng = np.random.default_rng(seed)
    for i in range(n):
        mdp = random_mdp(rng)
        horizon = int(rng.integers(3, 10))
        reward = rng.normal(-1.0, 1.0, mdp.n_states)
        _diagnose(*_call(fn, mdp, reward, horizon), mdp, reward, horizon, f"case {i}")
    # big rewards, both signs: exp(Q) overflows (or underflows to log 0) outside log space
    for k, scale in enumerate((400.0, -900.0)):
        mdp = random_mdp(rng)
        reward = scale * rng.uniform(0.5, 1.5, mdp.n_states)
        _diagnose(*_call(fn, mdp, reward, 6), mdp, reward, 6, f"large reward case {k}")
    return n + 2
