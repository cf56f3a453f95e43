"""Every solution passes its checker; every stub fails it with the intended hint."""

from pathlib import Path

import numpy as np
import pytest

from irltp_lite.exercises import ExerciseFailed, check, check_file
from irltp_lite.exercises.core import load_module

EXERCISES = Path(__file__).resolve().parents[1] / "exercises"
STUBS = sorted(EXERCISES.glob("ex[0-9][0-9]_*.py"))


def test_there_are_exercises():
    assert STUBS, f"no exercises found in {EXERCISES}"


SLOW_SOLUTIONS = {"ex05_entropy_ablation"}  # 8 quick SAC runs + the re-run: ~25 s CPU


@pytest.mark.parametrize(
    "stub",
    [pytest.param(p, marks=pytest.mark.slow) if p.stem in SLOW_SOLUTIONS else p for p in STUBS],
    ids=lambda p: p.stem,
)
def test_solution_passes(stub, monkeypatch):
    monkeypatch.setenv("IRLTP_QUICK", "1")  # the ablations' quick budgets
    solution = EXERCISES / "solutions" / stub.name
    assert solution.exists(), f"{stub.name} has no solution"
    assert all("passed" in m for m in check_file(solution))


@pytest.mark.parametrize("stub", STUBS, ids=lambda p: p.stem)
def test_stub_fails_with_the_intended_hint(stub):
    module = load_module(stub)
    hint = getattr(module, "STUB_HINT", "YOUR CODE HERE")
    with pytest.raises(ExerciseFailed, match=hint):
        check_file(stub)


def test_hex_round_hints_name_the_mistake():
    with pytest.raises(ExerciseFailed, match="breaks q \\+ r \\+ s = 0"):
        check("hex_round", lambda f: np.floor(np.asarray(f) + 0.5).astype(int))
    with pytest.raises(ExerciseFailed, match="LARGEST|largest"):

        def fix_first(f):  # always recomputes q, whatever rounded worst
            r = np.floor(np.asarray(f) + 0.5)
            r[0] = -(r[1] + r[2])
            return r.astype(int)

        check("hex_round", fix_first)


def test_hex_distance_hint_for_the_missing_half():
    with pytest.raises(ExerciseFailed, match="divide by 2"):
        check("hex_distance", lambda a, b: int(np.abs(a - b).sum()))


# --- exercises 2-7: each known mistake gets its own hint ---------------------------------------


def _svf(*, keep_absorbed=True, pull=False):
    def expected_svf(next_state, policy, start_dist, horizon, absorbing):
        D, visits = start_dist.copy(), np.zeros_like(start_dist)
        for t in range(horizon):
            visits += D
            if pull:  # s and s' swapped
                D_next = (policy[t] * D[next_state]).sum(axis=1)
            else:
                D_next = np.zeros_like(D)
                np.add.at(D_next, next_state, D[:, None] * policy[t])
            if keep_absorbed:
                D_next[absorbing] += D[absorbing]
            D = D_next
        return visits

    return expected_svf


def _svf_states_outside_time(next_state, policy, start_dist, horizon, absorbing):
    # yrlu/irl-imitation#1: mu[t, s_pre] of later states is still 0 when it is read
    mu = np.zeros((horizon, len(start_dist)))
    mu[0] = start_dist
    for s in range(len(start_dist)):
        for t in range(horizon - 1):
            mu[t + 1, s] = (mu[t][:, None] * policy[t] * (next_state == s)).sum() + (
                mu[t, s] if absorbing[s] else 0.0
            )
    return mu.sum(axis=0)


def test_svf_hints_name_the_mistake():
    with pytest.raises(ExerciseFailed, match="absorbing goal vanished"):
        check("expected_svf", _svf(keep_absorbed=False))
    with pytest.raises(ExerciseFailed, match="s and s' swapped"):
        check("expected_svf", _svf(pull=True))
    with pytest.raises(ExerciseFailed, match="loop over time outside"):
        check("expected_svf", _svf_states_outside_time)
    with pytest.raises(ExerciseFailed, match="sum the state-action visits over actions"):
        check(
            "expected_svf",
            lambda next_state, policy, start_dist, horizon, absorbing: np.zeros(next_state.shape),
        )


def _soft_vi(mode=""):
    from scipy.special import logsumexp

    def soft_value_iteration(next_state, valid, absorbing, reward, horizon):
        S, A = next_state.shape
        allowed = valid & ~absorbing[:, None]
        V, policy = np.zeros((horizon + 1, S)), np.zeros((horizon, S, A))
        for t in range(horizon - 1, -1, -1):
            r = reward[next_state] if mode == "next_reward" else reward[:, None]
            Q = np.where(allowed, r + V[t + 1][next_state], -np.inf)
            if mode == "exp_space":
                Z = (np.exp(Q) * allowed).sum(axis=1)
                v, pi = np.log(Z), np.exp(Q) / Z[:, None]
            else:
                v = Q.max(axis=1) if mode == "hard_max" else logsumexp(Q, axis=1)
                pi = np.exp(Q - logsumexp(Q, axis=1)[:, None])
            v = np.where(absorbing, 0.0, v)
            if mode == "z_score":
                v = np.where(absorbing, 0.0, (v - v[~absorbing].mean()) / v[~absorbing].std())
            V[t], policy[t] = v, np.where(allowed, np.nan_to_num(pi), 0.0)
        return V[:horizon], policy

    return soft_value_iteration


@pytest.mark.parametrize(
    "mode, hint",
    [
        ("hard_max", "log-sum-exp"),
        ("exp_space", "overflowed"),
        ("z_score", "z-scored"),
        ("next_reward", "R\\(s\\) vs R\\(s'\\)"),
    ],
)
def test_soft_value_iteration_hints_name_the_mistake(mode, hint):
    with np.errstate(all="ignore"), pytest.raises(ExerciseFailed, match=hint):
        check("soft_value_iteration", _soft_vi(mode))


def _sac_target(combine=np.minimum, sign=1.0, mask="done", logp="logp_next"):
    def soft_bellman_target(batch, gamma, alpha):
        soft_value = combine(batch["q1_next"], batch["q2_next"]) - sign * alpha * batch[logp]
        not_done = 1.0 if mask is None else 1.0 - batch[mask]
        return batch["reward"] + gamma * not_done * soft_value

    return soft_bellman_target


@pytest.mark.parametrize(
    "kwargs, hint",
    [
        (dict(mask=None), "\\(1 - done\\)"),
        (dict(combine=np.maximum), "MIN of the two target critics"),
        (dict(sign=-1.0), "sign of the entropy term"),
        (dict(logp="logp"), "NEXT action"),
    ],
)
def test_sac_target_hints_name_the_mistake(kwargs, hint):
    with pytest.raises(ExerciseFailed, match=hint):
        check("sac_target", _sac_target(**kwargs))


def test_sac_target_reference_passes_and_column_output_is_caught():
    check("sac_target", _sac_target())
    with pytest.raises(ExerciseFailed, match="batch's shape"):
        check("sac_target", lambda b, g, a: _sac_target()(b, g, a)[:, None])


def test_silent_bug_half_fixes_get_a_shape_hint():
    import torch

    def all_columns(reward, done, q1, q2, logp_next, gamma=0.99, alpha=0.2):
        # "fixed" by making everything (B, 1): no broadcast, but the wrong shape
        return reward[:, None] + gamma * (1 - done[:, None]) * (
            torch.min(q1, q2) - alpha * logp_next[:, None]
        )

    with pytest.raises(ExerciseFailed, match="squeeze the critics' last dimension"):
        check("silent_bug", all_columns)

    def wrong_sign(reward, done, q1, q2, logp_next, gamma=0.99, alpha=0.2):
        return reward + gamma * (1 - done) * (torch.min(q1, q2).squeeze(-1) + alpha * logp_next)

    with pytest.raises(ExerciseFailed, match="shape is right now"):
        check("silent_bug", wrong_sign)


def _fake_entropy_results(exploration_zero=False, same=False):
    from irltp_lite.exercises.ablation import ALPHAS

    def entropy_ablation(config):
        k = [0 if same else i for i in range(len(ALPHAS))]
        row = dict(success=1.0, coverage=0.5, action_jerk=0.1, final_alpha=0.1)
        return {
            name: [
                {**row, "action_spread": 0.0 if exploration_zero else 0.1 * (k[i] + 1)}
                for _ in config.seeds
            ]
            for i, name in enumerate(ALPHAS)
        }

    return entropy_ablation


def test_entropy_ablation_hints_without_training(monkeypatch):
    monkeypatch.setenv("IRLTP_QUICK", "1")
    with pytest.raises(ExerciseFailed, match="same numbers"):
        check("entropy_ablation", _fake_entropy_results(same=True))
    with pytest.raises(ExerciseFailed, match="keys"):
        check("entropy_ablation", lambda config: {"alpha_auto": {}})
    with pytest.raises(ExerciseFailed, match="one dict per seed"):
        check("entropy_ablation", lambda config: {name: {} for name in _ALPHA_NAMES})


_ALPHA_NAMES = ("alpha_auto", "alpha_0", "alpha_0.05", "alpha_0.2")


@pytest.mark.slow
def test_entropy_ablation_catches_numbers_not_measured(monkeypatch):
    # one quick SAC run (the checker's re-measurement of alpha_0.2): invented numbers are caught
    monkeypatch.setenv("IRLTP_QUICK", "1")
    with pytest.raises(ExerciseFailed, match="re-running that variant with seed"):
        check("entropy_ablation", _fake_entropy_results())


def test_reward_feature_ablation_hints():
    from irltp_lite.exercises.core import load_module

    solution = load_module(EXERCISES / "solutions" / "ex06_reward_feature_ablation.py")
    cache = {}

    def measured(config):  # the solution's numbers, measured once for both mutants
        if config not in cache:
            cache[config] = solution.reward_feature_ablation(config)
        return {k: dict(v) for k, v in cache[config].items()}

    def nothing_dropped(config):
        result = measured(config)
        result["no_clearance"] = dict(result["all_features"])
        return result

    with pytest.raises(ExerciseFailed, match="both variants gave the same numbers"):
        check("reward_feature_ablation", nothing_dropped)

    def learned_with_one_reward(config):  # no_clearance re-uses all_features' plans
        result = measured(config)
        result["no_clearance"] = {**result["all_features"], "collisions_per_100": 1.0}
        return result

    with pytest.raises(ExerciseFailed, match="re-running that variant"):
        check("reward_feature_ablation", learned_with_one_reward)

    def swapped(config):  # the variants' numbers exchanged: the re-measurement disagrees
        result = measured(config)
        return {"all_features": result["no_clearance"], "no_clearance": result["all_features"]}

    with pytest.raises(ExerciseFailed, match="re-running that variant"):
        check("reward_feature_ablation", swapped)


def test_every_exercise_is_registered_and_has_its_checker():
    import importlib

    from irltp_lite.exercises.core import CHECKERS

    for name, (module, _) in CHECKERS.items():
        assert callable(getattr(importlib.import_module(module), f"check_{name}")), name
    listed = {n for stub in STUBS for n in load_module(stub).EXERCISES}
    assert listed == set(CHECKERS), listed ^ set(CHECKERS)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(5))
def test_reward_feature_ablation_fact_holds_on_five_seeds(seed):
    # ~4 s CPU a seed: the solution passes the checker (and so its fact) on seeds 0-4
    solution = load_module(EXERCISES / "solutions" / "ex06_reward_feature_ablation.py")
    assert "passed" in check("reward_feature_ablation", solution.reward_feature_ablation, seed=seed)
