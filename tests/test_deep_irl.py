"""Deep MaxEnt IRL: network shape, occupancy recovery with an MLP reward, seeding, divergence."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from irltp_lite.errors import DivergenceError  # noqa: E402
from irltp_lite.geo.mdp import TabularMDP  # noqa: E402
from irltp_lite.geo.world import HexWorld  # noqa: E402
from irltp_lite.irl.deep import (  # noqa: E402
    DeepMaxEntConfig,
    RewardNet,
    deep_maxent_irl,
    predict,
    state_action_inputs,
)
from irltp_lite.irl.maxent import (  # noqa: E402
    build_problem,
    evaluate_reward,
    expected_svf,
    problem_from_occupancy,
    soft_value_iteration,
)

torch.set_num_threads(1)


def small_mdp() -> TabularMDP:
    world = HexWorld.empty((3, 3, 1))
    m = TabularMDP.from_world(world, np.array([2, 2, 0]), features=False)
    return TabularMDP(m.next_state, m.valid, m.terminal, np.ones(m.n_states) * ~m.terminal)


def true_occupancy(mdp: TabularMDP, reward: np.ndarray, horizon: int) -> np.ndarray:
    """``(T, S, A)`` occupancy of the MaxEnt policy of ``reward``, step by step."""
    policy = soft_value_iteration(mdp, reward, horizon=horizon).policy
    D, out = mdp.start_dist.copy(), np.zeros(policy.shape)
    for t in range(horizon):
        out[t] = D[:, None] * policy[t]
        nxt = np.bincount(mdp.next_state.ravel(), out[t].ravel(), minlength=mdp.n_states)
        D = nxt + D * mdp.absorbing
    return out


def test_reward_net_is_two_relu_layers_and_a_linear_output(torch_seed):
    net = RewardNet(7, (16, 8))
    layers = list(net.body)
    kinds = [type(m).__name__ for m in layers]
    assert kinds == ["Linear", "ReLU", "Linear", "ReLU", "Linear"]
    assert layers[0].in_features == 7 and layers[-1].out_features == 1
    out = net(torch.zeros(5, 7))
    assert out.shape == (5,)
    with pytest.raises(ValueError):
        RewardNet(3, (4, 4, 4))


def test_state_action_inputs_join_state_features_and_move():
    phi = np.arange(6.0).reshape(3, 2)
    x = state_action_inputs(phi, 4, np.ones((3, 4, 1)))
    assert x.shape == (3, 4, 2 + 4 + 1)
    np.testing.assert_array_equal(x[1, 2], [2, 3, 0, 0, 1, 0, 1])


@pytest.mark.parametrize("kind", ["state", "state_action"])
def test_mlp_reward_recovers_true_occupancy(kind, torch_seed):
    """imitation's test_mce_irl style: occupancy from a known reward, train on it, compare."""
    mdp = small_mdp()
    S, A, T = mdp.n_states, mdp.n_actions, 6
    rng = np.random.default_rng(0)
    if kind == "state":
        reward_true = rng.normal(size=S) - 1.0
        feats = np.eye(S)  # r_θ(φ(s)) with one-hot φ
    else:
        reward_true = rng.normal(size=(S, A)) - 1.0
        feats = state_action_inputs(np.eye(S), A)  # r_θ(φ(s), a)
    occ = true_occupancy(mdp, reward_true, T)
    problem = problem_from_occupancy(mdp, occ, features=feats, kind=kind)
    cfg = DeepMaxEntConfig(
        hidden=(32, 32), horizon=T, iterations=1500, lr=1e-2, weight_decay=0.0, tol=2e-5
    )
    res = deep_maxent_irl(problem, config=cfg)
    reward = problem.reward(res.row_rewards(problem.table))
    learned = expected_svf(mdp, soft_value_iteration(mdp, reward, horizon=T).policy)
    np.testing.assert_allclose(learned.state_action, occ.sum(axis=0), atol=1e-3)
    h = res.history
    assert h["nll"][-1] < h["nll"][0]


def demo_problem(seed: int = 0):
    mdp = small_mdp()
    S, A = mdp.n_states, mdp.n_actions
    rng = np.random.default_rng(seed)
    pol = soft_value_iteration(mdp, rng.normal(size=(S, A)), horizon=6).policy
    trajs = []
    for _ in range(8):
        s = int(rng.choice(np.flatnonzero(~mdp.absorbing)))
        states, actions = [s], []
        for t in range(6):
            if mdp.absorbing[s]:
                break
            a = int(rng.choice(A, p=pol[t, s]))
            s = int(mdp.next_state[s, a])
            states.append(s)
            actions.append(a)
        trajs.append((np.array(states), np.array(actions)))
    feats = state_action_inputs(rng.normal(size=(S, 3)), A)
    return mdp, trajs, feats


def test_same_seed_same_reward_and_early_stopping_keeps_best():
    mdp, trajs, feats = demo_problem()
    fit = build_problem(mdp, trajs[:5], features=[feats])
    val = build_problem(mdp, trajs[5:], features=[feats])
    cfg = DeepMaxEntConfig(
        hidden=(16, 16), horizon=6, iterations=40, lr=3e-2, patience=3, eval_every=1, seed=7
    )
    a = deep_maxent_irl(fit, config=cfg, validation=val)
    b = deep_maxent_irl(fit, config=cfg, validation=val)
    np.testing.assert_array_equal(predict(a.net, fit.table), predict(b.net, fit.table))
    hist = a.history["val_nll_per_step"]
    got = evaluate_reward(val, val.reward(predict(a.net, val.table)), horizon=6)
    assert got.nll * val.n_trajectories / val.n_steps == pytest.approx(min(hist), rel=1e-5)
    assert a.best_iteration <= a.iterations
    c = deep_maxent_irl(
        fit, config=DeepMaxEntConfig(hidden=(16, 16), horizon=6, iterations=3, seed=8)
    )
    assert not np.allclose(predict(c.net, fit.table), predict(a.net, fit.table))


def test_nan_features_raise_divergence():
    mdp, trajs, feats = demo_problem()
    feats = feats.copy()
    feats[0, 0, 0] = np.nan
    problem = build_problem(mdp, trajs, features=[feats])
    with pytest.raises(DivergenceError):
        deep_maxent_irl(problem, config=DeepMaxEntConfig(horizon=6, iterations=2))
