"""Tests of the minimal SAC (paper §3.3, Eq. 11–12): the math against independent computations,
learning on a tiny contextual bandit, determinism, save/load, hooks and failure modes."""

from __future__ import annotations

import math
import os

import gymnasium as gym
import numpy as np
import pytest
import torch

from irltp_lite.errors import DivergenceError, InvalidInputError, SchemaVersionError
from irltp_lite.rl import SAC, ReplayBuffer, SACConfig, polyak_update, soft_bellman_target
from irltp_lite.rl.networks import SquashedGaussianActor, squashed_gaussian_log_prob

GAIN = 1.5  # the bandit's best action is GAIN * obs, inside the Box(-2, 2)


class BanditEnv(gym.Env):
    """1-D contextual bandit: obs c ~ U(−1, 1), action in [−2, 2], reward −(a − 1.5c)², 1 step."""

    def __init__(self) -> None:
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.action_space = gym.spaces.Box(-2.0, 2.0, (1,), np.float32)
        self._obs = np.zeros(1, np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._obs = self.np_random.uniform(-1, 1, 1).astype(np.float32)
        return self._obs.copy(), {}

    def step(self, action):
        reward = -float((action[0] - GAIN * self._obs[0]) ** 2)
        return self._obs.copy(), reward, True, False, {}


def small_config(**kw) -> SACConfig:
    base = dict(
        hidden_sizes=(32, 32), batch_size=64, buffer_size=5000, learning_starts=64, lr=3e-3, seed=0
    )
    return SACConfig(**{**base, **kw})


OBS_GRID = np.linspace(-0.9, 0.9, 7, dtype=np.float32)[:, None]


# ----------------------------------------------------------------- squashed Gaussian log-prob
def _density_by_change_of_variables(a, mu, sigma, center, scale):
    """p(a) = N(u; mu, σ) / |df/du| with f(u) = center + scale·tanh(u), df/du by finite differences."""
    u = np.arctanh((a - center) / scale)
    h = 1e-6
    dfdu = (scale * np.tanh(u + h) - scale * np.tanh(u - h)) / (2 * h)
    gauss = np.exp(-0.5 * ((u - mu) / sigma) ** 2) / (sigma * math.sqrt(2 * math.pi))
    return gauss / np.abs(dfdu)


def test_log_prob_matches_change_of_variables():
    mu, log_sigma, center, scale = 0.3, -0.4, 0.5, 2.0
    a = np.linspace(center - 0.99 * scale, center + 0.99 * scale, 201)
    u = torch.from_numpy(np.arctanh((a - center) / scale))[:, None]
    log_std = torch.full_like(u, log_sigma)
    eps = (u - mu) / math.exp(log_sigma)
    ours = squashed_gaussian_log_prob(u, eps, log_std, math.log(scale)).numpy()
    ref = _density_by_change_of_variables(a, mu, math.exp(log_sigma), center, scale)
    np.testing.assert_allclose(np.exp(ours), ref, rtol=1e-5)
    # The density integrates to one over the Box (a missing scale Jacobian would give 1/scale).
    fine = np.linspace(center - scale + 1e-9, center + scale - 1e-9, 200_001)
    uf = torch.from_numpy(np.arctanh((fine - center) / scale))[:, None]
    lf = squashed_gaussian_log_prob(
        uf, (uf - mu) / math.exp(log_sigma), torch.full_like(uf, log_sigma), math.log(scale)
    )
    assert np.trapezoid(np.exp(lf.numpy()), fine) == pytest.approx(1.0, abs=1e-3)


def test_log_prob_stays_finite_when_tanh_saturates():
    # tanh(15) rounds to 1 in float32: log(1 - tanh²) would be -inf; the pre-tanh form is exact.
    u = torch.tensor([[15.0], [-15.0], [0.0]])
    logp = squashed_gaussian_log_prob(u, torch.zeros_like(u), torch.zeros_like(u), 0.0)
    u64 = np.float64([15.0, -15.0, 0.0])
    log_cosh = np.abs(u64) + np.log1p(np.exp(-2 * np.abs(u64))) - math.log(2)  # exact, no tanh
    ref = -0.5 * math.log(2 * math.pi) + 2 * log_cosh  # log N(u; u, 1) − log(sech² u)
    assert torch.isfinite(logp).all()
    np.testing.assert_allclose(logp.numpy(), ref, rtol=1e-6)


def test_monte_carlo_histogram_matches_density():
    """Samples of `actor.sample` land in each bin as often as the integral of exp(log π) says."""
    torch.manual_seed(0)
    actor = SquashedGaussianActor(2, 1, (8,))
    n = 200_000
    obs = torch.zeros(n, 2)
    with torch.no_grad():
        a, _ = actor.sample(obs, torch.randn(n, 1), 0.0)
        mu, log_std = (x[0, 0].item() for x in actor(obs[:1]))
    counts, edges = np.histogram(a.numpy()[:, 0], bins=20, range=(-0.95, 0.95))
    probs = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        grid = torch.linspace(lo, hi, 201, dtype=torch.float64)[:, None]
        u = torch.atanh(grid)  # fine here: a grid of given actions, not our own samples
        logp = squashed_gaussian_log_prob(
            u, (u - mu) / math.exp(log_std), torch.full_like(u, log_std), 0.0
        )
        probs.append(np.trapezoid(np.exp(logp.numpy()), grid.numpy()[:, 0]))
    expected = np.array(probs) * n
    sd = np.sqrt(expected)  # Poisson-like counting noise
    assert np.all(np.abs(counts - expected) < 5 * sd + 1), (counts, expected)


def test_entropy_equals_minus_mean_log_prob():
    torch.manual_seed(1)
    mu, log_sigma, scale = np.array([0.2, -0.7]), np.array([-0.5, 0.3]), np.array([2.0, 0.5])
    # Entropy by quadrature, dimension by dimension (independent coordinates add up).
    entropy = 0.0
    for d in range(2):
        a = np.linspace(-scale[d] + 1e-9, scale[d] - 1e-9, 400_001)
        p = _density_by_change_of_variables(a, mu[d], math.exp(log_sigma[d]), 0.0, scale[d])
        entropy += -np.trapezoid(np.where(p > 0, p * np.log(np.maximum(p, 1e-300)), 0.0), a)
    n = 400_000
    eps = torch.randn(n, 2, dtype=torch.float64)
    log_std = torch.tensor(log_sigma).expand(n, 2)
    u = torch.tensor(mu) + log_std.exp() * eps
    logp = squashed_gaussian_log_prob(u, eps, log_std, float(np.log(scale).sum()))
    assert -logp.mean().item() == pytest.approx(entropy, abs=0.01)


# ----------------------------------------------------------------- pure functions
def test_polyak_update_tau_zero_one_and_between():
    p = [torch.randn(3, 4), torch.randn(5)]
    t0 = [torch.randn(3, 4), torch.randn(5)]
    t = [x.clone() for x in t0]
    polyak_update(p, t, 0.0)
    assert all(torch.equal(a, b) for a, b in zip(t, t0, strict=True))
    polyak_update(p, t, 0.3)
    for a, b, c in zip(t, t0, p, strict=True):
        torch.testing.assert_close(a, 0.3 * c + 0.7 * b)
    polyak_update(p, t, 1.0)
    assert all(torch.equal(a, b) for a, b in zip(t, p, strict=True))


def test_soft_bellman_target_hand_computed():
    args = dict(
        reward=[1.0, 2.0],
        done=[0.0, 1.0],
        q1_next=[3.0, 5.0],
        q2_next=[4.0, 1.0],
        logp_next=[-1.0, 2.0],
    )
    expected = [1.0 + 0.9 * (3.0 - 0.5 * -1.0), 2.0]  # min(3, 4) = 3; the terminal row: r only
    y_np = soft_bellman_target(gamma=0.9, alpha=0.5, **{k: np.array(v) for k, v in args.items()})
    y_t = soft_bellman_target(
        gamma=0.9, alpha=torch.tensor(0.5), **{k: torch.tensor(v) for k, v in args.items()}
    )
    np.testing.assert_allclose(y_np, expected)
    assert y_t.shape == (2,)  # no (B, B) broadcasting slip
    np.testing.assert_allclose(y_t.numpy(), expected)


def test_replay_buffer_memory_and_wraparound():
    buf = ReplayBuffer(obs_dim=3, act_dim=2, capacity=4, batch_size=8)
    assert buf.nbytes == 4 * (2 * 3 + 2 + 2) * 4
    for k in range(6):
        buf.add(np.full(3, k), np.zeros(2), np.full(3, k + 1), float(k), k % 2 == 1)
    assert len(buf) == 4 and buf.pos == 2
    assert sorted(buf.data[:, buf.reward_col]) == [2.0, 3.0, 4.0, 5.0]
    batch = buf.sample(np.random.default_rng(0)).numpy()
    assert set(batch[:, buf.reward_col]) <= {2.0, 3.0, 4.0, 5.0}
    np.testing.assert_array_equal(batch[:, buf.next_obs_slice][:, 0], batch[:, 0] + 1)


# ----------------------------------------------------------------- learning and hooks
@pytest.fixture(scope="module")
def trained() -> SAC:  # ~2 s of CPU; more on a shared machine
    agent = SAC(BanditEnv(), small_config())
    agent.learn(400, progress=False)
    return agent


@pytest.mark.slow
def test_sac_learns_the_bandit(trained):
    err = np.abs(trained.predict(OBS_GRID)[:, 0] - GAIN * OBS_GRID[:, 0])
    assert err.max() < 0.3 and err.mean() < 0.15, err
    assert np.mean(trained.episode_returns[-50:]) > np.mean(trained.episode_returns[:50]) + 0.5


def test_numpy_predict_tracks_the_torch_actor(trained):
    # The numpy weights are views of the parameters: still in sync after hundreds of updates.
    with torch.no_grad():
        mu, _ = trained.actor(torch.from_numpy(OBS_GRID))
    np.testing.assert_allclose(trained.predict(OBS_GRID), 2.0 * np.tanh(mu.numpy()), atol=1e-5)
    with pytest.raises(InvalidInputError, match="observation shape"):
        trained.predict(np.zeros(3))


def test_detached_critic_passes_gradient_to_actions_only():
    from irltp_lite.rl.networks import TwinCritic

    critic = TwinCritic(3, 1, (16,))
    x = torch.randn(5, 4, requires_grad=True)
    critic(x, detach=True).sum().backward()
    assert x.grad is not None and x.grad.abs().sum() > 0
    assert all(p.grad is None for p in critic.parameters())


@pytest.mark.slow
def test_reward_fn_is_used_at_sample_time():
    def opposite(obs, action, next_obs, terminated):  # the env says +1.5c, this reward says −1.5c
        return -((action[:, 0] + GAIN * obs[:, 0]) ** 2)

    agent = SAC(BanditEnv(), small_config(), reward_fn=opposite)
    agent.learn(400, progress=False)
    err = np.abs(agent.predict(OBS_GRID)[:, 0] + GAIN * OBS_GRID[:, 0])
    assert err.max() < 0.3 and err.mean() < 0.15, err


def test_same_seed_same_learning_curve_and_weights():
    runs = []
    for seed in (3, 3, 4):
        agent = SAC(BanditEnv(), small_config(seed=seed))
        agent.learn(150, progress=False)
        runs.append(agent)
    a, b, c = runs
    assert a.episode_returns == b.episode_returns
    for (k, x), y in zip(a.actor.state_dict().items(), b.actor.state_dict().values(), strict=True):
        assert torch.equal(x, y), k
    assert a.episode_returns != c.episode_returns


def test_save_load_same_predictions_and_same_continuation(tmp_path):
    agent = SAC(BanditEnv(), small_config(seed=5))
    agent.learn(120, progress=False)
    path = tmp_path / "sac.pt"
    agent.save(path)
    assert os.listdir(tmp_path) == ["sac.pt"]  # atomic write leaves no temp file
    loaded = SAC.load(path, env=BanditEnv())
    np.testing.assert_array_equal(loaded.predict(OBS_GRID), agent.predict(OBS_GRID))
    assert SAC.load(path).predict(OBS_GRID).tolist() == agent.predict(OBS_GRID).tolist()
    agent.learn(80, progress=False)
    loaded.learn(80, progress=False)
    assert loaded.episode_returns == agent.episode_returns
    assert loaded.num_timesteps == agent.num_timesteps == 200
    np.testing.assert_array_equal(loaded.predict(OBS_GRID), agent.predict(OBS_GRID))
    assert loaded.alpha == agent.alpha


def test_load_rejects_other_schema_and_other_env(tmp_path):
    agent = SAC(BanditEnv(), small_config())
    path = tmp_path / "sac.pt"
    agent.save(path)
    state = torch.load(path, weights_only=True)
    state["schema_version"] = 99
    torch.save(state, tmp_path / "old.pt")
    with pytest.raises(SchemaVersionError, match="schema"):
        SAC.load(tmp_path / "old.pt")
    with pytest.raises(InvalidInputError, match="spaces"):
        SAC.load(path, env=gym.make("Pendulum-v1"))


def test_nan_reward_fn_raises_divergence():
    agent = SAC(BanditEnv(), small_config(), reward_fn=lambda o, a, n, d: np.full(len(o), np.nan))
    with pytest.raises(DivergenceError, match=r"reward \(reward_fn\).*step 65"):
        agent.learn(100, progress=False)


def test_callback_can_stop_and_sees_history():
    seen = []

    def cb(info):
        seen.append((info.step, info.episode, len(info.episode_returns)))
        return info.step < 10

    agent = SAC(BanditEnv(), small_config())
    agent.learn(100, callback=cb, progress=False)
    assert agent.num_timesteps == 10 and seen[-1] == (10, 10, 10)


def _denormal_survives() -> bool:
    tiny = torch.tensor([1e-39])  # below float32's smallest normal, 1.18e-38
    return bool((tiny * 1.0).item() != 0.0)


@pytest.mark.parametrize("flush", [True, False])
def test_denormals_are_flushed_only_inside_learn(flush):
    inside = []
    agent = SAC(BanditEnv(), small_config(flush_denormal=flush))
    agent.learn(5, callback=lambda info: inside.append(_denormal_survives()), progress=False)
    assert inside == [not flush] * 5
    assert _denormal_survives()  # code outside learn computes as before


def test_prefill_and_behaviour_cloning(rng):
    agent = SAC(BanditEnv(), small_config())
    obs = rng.uniform(-1, 1, (512, 1)).astype(np.float32)
    actions = GAIN * obs
    n = agent.prefill(
        {
            "obs": obs,
            "action": actions,
            "next_obs": obs,
            "reward": np.zeros(512),
            "terminated": np.ones(512),
        }
    )
    assert n == 512 and len(agent.buffer) == 512
    np.testing.assert_allclose(agent.buffer.data[:512, agent.buffer.act_slice], actions / 2.0)
    losses = agent.pretrain_bc(obs, actions, epochs=30, batch_size=128)
    assert losses[-1] < losses[0] - 1.0
    np.testing.assert_allclose(agent.predict(OBS_GRID), GAIN * OBS_GRID, atol=0.1)
    with pytest.raises(InvalidInputError, match="actions"):
        agent.pretrain_bc(obs, np.zeros((512, 2)))


def test_mse_cloning_warmup_and_bc_term_keep_the_cloned_actor(rng):
    from dataclasses import replace

    obs = rng.uniform(-1, 1, (512, 1)).astype(np.float32)
    actions = GAIN * obs
    agent = SAC(BanditEnv(), replace(small_config(), actor_warmup=50, learning_starts=0))
    losses = agent.pretrain_bc(obs, actions, epochs=30, batch_size=128, objective="mse")
    assert losses[-1] < 0.05 * losses[0]
    np.testing.assert_allclose(agent.predict(OBS_GRID), GAIN * OBS_GRID, atol=0.1)
    before = [p.detach().clone() for p in agent.actor.parameters()]
    agent.learn(50, progress=False)  # 50 updates of warm-up: critics only
    assert agent.n_updates == 50
    assert all(torch.equal(a, b) for a, b in zip(before, agent.actor.parameters(), strict=True))
    # a reward that pays the opposite action: the BC term holds the actor near the expert's
    anti = lambda o, a, o2, d: -((a[:, 0] + GAIN * o[:, 0]) ** 2)  # noqa: E731
    pulled = {}
    for weight in (0.0, 10.0):
        agent = SAC(BanditEnv(), replace(small_config(), bc_weight=weight), reward_fn=anti)
        agent.pretrain_bc(obs, actions, epochs=30, batch_size=128, objective="mse")
        agent.set_bc_data(obs, actions)
        agent.learn(300, progress=False)
        pulled[weight] = float(np.abs(agent.predict(OBS_GRID) - GAIN * OBS_GRID).mean())
    assert pulled[10.0] < 0.5 * pulled[0.0]
    with pytest.raises(InvalidInputError, match="objective"):
        agent.pretrain_bc(obs, actions, objective="l1")


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("lr", -1e-3),
        ("hidden_sizes", ()),
        ("gamma", 1.5),
        ("alpha", "big"),
        ("batch_size", 0),
        ("tau", -0.1),
        ("alpha", -1.0),
    ],
)
def test_config_validation_names_the_field(field, value):
    with pytest.raises(InvalidInputError, match=f"SACConfig.{field}"):
        SACConfig(**{field: value})


def test_rejects_unbounded_or_discrete_action_space():
    env = BanditEnv()
    env.action_space = gym.spaces.Discrete(3)
    with pytest.raises(InvalidInputError, match="action space"):
        SAC(env, small_config())


def test_scalar_adam_matches_torch_adam():
    from irltp_lite.rl.scalar_adam import ScalarAdam

    x = torch.tensor(0.3, dtype=torch.float64, requires_grad=True)
    opt = torch.optim.Adam([x], lr=0.01)
    ours, y = ScalarAdam(0.01), 0.3
    for g in (1.0, -2.0, 0.5, 3.0, -0.1):
        x.grad = torch.tensor(g, dtype=torch.float64)
        opt.step()
        y = ours.step(y, g)
        assert y == pytest.approx(x.item(), rel=1e-12)
