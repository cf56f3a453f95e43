"""Exercise 2 checker: the MaxEnt IRL forward pass, expected state visitation (Ziebart et al. 2008,
IRL-TP §3.2, the μ_π of Eq. 7 and the gradient of Eq. 10).

The reference is `irltp_lite.irl.maxent.expected_svf` on random small hex MDPs
(`irltp_lite.geo.mdp.TabularMDP.from_world`) with time-varying soft-optimal policies. When the
student's answer differs, it is compared with the classic wrong variants to name the mistake.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from irltp_lite.exercises.core import ExerciseFailed
from irltp_lite.geo.mdp import TabularMDP
from irltp_lite.geo.world import make_scenario
from irltp_lite.irl.maxent import expected_svf, soft_value_iteration


def random_mdp(rng: np.random.Generator, shape: tuple[int, int, int] = (4, 4, 2)) -> TabularMDP:
    """A small random hex MDP (medium density, absorbing goal, deterministic moves)."""
    scenario = make_scenario(shape, "medium", int(rng.integers(2**31)))
    return TabularMDP.from_world(
        scenario.world, scenario.goal, start=scenario.start, features=False
    )


def random_case(rng: np.random.Generator) -> dict:
    """Inputs of one forward-pass case: a soft-optimal policy under a random reward r(s)."""
    mdp = random_mdp(rng)
    horizon = int(rng.integers(6, 13))
    reward = rng.normal(-1.0, 1.0, mdp.n_states)
    policy = soft_value_iteration(mdp, reward, horizon=horizon, keep_q=False).policy
    free = ~mdp.absorbing
    start = np.where(free, rng.random(mdp.n_states), 0.0)  # spread mass: every bug shows
    start *= rng.uniform(1.0, 3.0) / start.sum()
    return dict(
        next_state=mdp.next_state.copy(),
        policy=policy,
        start_dist=start,
        horizon=horizon,
        absorbing=mdp.absorbing.copy(),
        mdp=mdp,
    )


# --- wrong variants, to name the mistake ------------------------------------------------------


def _forward(
    case: dict,
    *,
    keep_absorbed: bool = True,
    after_move: bool = False,
    pull: bool = False,
    first_policy: bool = False,
    weight_by_policy: bool = True,
) -> np.ndarray:
    """The forward pass with one classic mistake switched on (all off = the right answer)."""
    nxt, policy, absorbing = case["next_state"], case["policy"], case["absorbing"]
    D, total = case["start_dist"].astype(float), np.zeros(len(case["start_dist"]))
    for t in range(case["horizon"]):
        if not after_move:
            total += D
        pi = policy[0] if first_policy else policy[t]
        if not weight_by_policy:
            pi = (pi > 0).astype(float)
        if pull:  # D'(s) = Σ_a π(a|s) D(next(s, a)): s and s' swapped
            D_next = (pi * D[nxt]).sum(axis=1)
        else:
            D_next = np.bincount(nxt.ravel(), (D[:, None] * pi).ravel(), minlength=len(D))
        if keep_absorbed:
            D_next[absorbing] += D[absorbing]
        D = D_next
        if after_move:
            total += D
    return total


def _state_outside_time(case: dict) -> np.ndarray:
    """yrlu/irl-imitation#1: the loop over states outside the loop over time reads D_t(s_pre)
    of predecessors not computed yet (still zero)."""
    nxt, policy, absorbing = case["next_state"], case["policy"], case["absorbing"]
    S, T = len(case["start_dist"]), case["horizon"]
    mu = np.zeros((T, S))
    mu[0] = case["start_dist"]
    for s in range(S):
        for t in range(T - 1):
            flow = (mu[t][:, None] * policy[t] * (nxt == s)).sum()
            mu[t + 1, s] = flow + (mu[t, s] if absorbing[s] else 0.0)
    return mu.sum(axis=0)


HINTS: tuple[tuple[Callable[[dict], np.ndarray], str], ...] = (
    (
        lambda c: _forward(c, keep_absorbed=False),
        "mass that reached the absorbing goal vanished: it must STAY there every later step "
        "(add D_t(s) back for absorbing s; their policy rows are all zero)",
    ),
    (
        _state_outside_time,
        "you loop over states outside the loop over time, so D_t of later states is still zero "
        "when you use it: loop over time outside and vectorise over states",
    ),
    (
        lambda c: _forward(c, pull=True),
        "you gathered D[next_state] (s and s' swapped): mass flows FROM s TO s' = "
        "next_state[s, a]; scatter-add it onto s' (np.add.at or np.bincount)",
    ),
    (
        lambda c: _forward(c, after_move=True),
        "off by one step: count D_0 (the start mass) to D_{T-1}, not D_1 to D_T",
    ),
    (
        lambda c: _forward(c, first_policy=True),
        "the policy is time-varying: use policy[t] at step t, not policy[0] throughout",
    ),
    (
        lambda c: _forward(c, weight_by_policy=False),
        "each move must be weighted by its probability π_t(a|s) before summing over actions",
    ),
)


def check_expected_svf(fn: Callable, *, seed: int = 0, n: int = 20) -> int:
    """Compare ``fn(next_state (S, A), policy (T, S, A), start_dist (S,), horizon, absorbing (S,))
    -> (S,)`` with `irltp_lite.irl.maxent.expected_svf` (its ``.state``)."""
    rng = np.random.default_rng(seed)
    for i in range(n):
        case = random_case(rng)
        args = {
            k: np.copy(v) if isinstance(v, np.ndarray) else v for k, v in case.items() if k != "mdp"
        }
        got = np.asarray(fn(**args), dtype=float)
        want = expected_svf(
            case["mdp"], case["policy"], start_dist=case["start_dist"], horizon=case["horizon"]
        ).state
        S, A = case["next_state"].shape
        if got.shape == (S, A):
            raise ExerciseFailed(
                f"expected_svf: returned shape {got.shape} = (S, A); sum the state-action "
                "visits over actions to get the state visitation (S,)"
            )
        if got.shape != (S,):
            raise ExerciseFailed(f"expected_svf: return a ({S},) array, got shape {got.shape}")
        if np.allclose(got, want, rtol=1e-7, atol=1e-9):
            continue
        for variant, hint in HINTS:
            if np.allclose(got, variant(case), rtol=1e-7, atol=1e-9):
                raise ExerciseFailed(f"expected_svf (case {i}): {hint}")
        mass, expected_mass = got.sum(), case["horizon"] * case["start_dist"].sum()
        where = int(np.argmax(np.abs(got - want)))
        raise ExerciseFailed(
            f"expected_svf (case {i}): state {where} got {got[where]:.6g}, expected "
            f"{want[where]:.6g}; total mass {mass:.6g} (should be horizon × start mass = "
            f"{expected_mass:.6g}: each step carries all the mass, the goal keeps its share)"
        )
    return n
