"""GAIL and AIRL (`irltp_lite.irl.adversarial`) on tasks whose answer is known: the discriminator
separates a known expert from the agent on Pendulum, the reward sees actions on the
discriminator's scale, terminal steps earn the absorbing state's value, and AIRL's shaping term
recovers the soft value (the potential) of a toy chain up to a constant."""

import gymnasium as gym
import numpy as np
import pytest
import torch

from irltp_lite.demos.transitions import Transitions
from irltp_lite.irl.adversarial import (
    AdversarialConfig,
    AdversarialImitation,
    Discriminator,
    PairBatch,
    discriminator_loss,
)
from irltp_lite.rl import SACConfig


def _damping_expert(episodes: int = 3) -> Transitions:
    """A known deterministic Pendulum policy, torque −θ̇ (clipped to ±2), as expert pairs."""
    env = gym.make("Pendulum-v1")
    obs_l, act_l, next_l = [], [], []
    for k in range(episodes):
        obs, _ = env.reset(seed=100 + k)
        for _ in range(200):
            a = np.clip([-obs[2]], -2.0, 2.0).astype(np.float32)
            nxt, *_ = env.step(a)
            obs_l.append(obs), act_l.append(a / 2.0), next_l.append(nxt)  # actions in [−1, 1]
            obs = nxt
    n = len(obs_l)
    return Transitions(
        obs=np.asarray(obs_l, np.float32),
        actions=np.asarray(act_l, np.float32),
        next_obs=np.asarray(next_l, np.float32),
        terminated=np.zeros(n, bool),
        episode=np.repeat(np.arange(episodes), 200),
        t=np.tile(np.arange(200), episodes),
    )


def _learner(kind: str, expert: Transitions) -> AdversarialImitation:
    torch.set_num_threads(1)
    cfg = AdversarialConfig(
        kind=kind,
        hidden_sizes=(32, 32),
        round_steps=200,
        disc_steps=40,
        lr=1e-3,
        grad_penalty=10.0,
        seed=0,
    )
    sac = SACConfig(hidden_sizes=(16, 16), learning_starts=5000, buffer_size=5000, seed=0)
    return AdversarialImitation(gym.make("Pendulum-v1"), expert, cfg, sac)


@pytest.mark.parametrize("kind", ["gail", "airl"])
def test_discriminator_scores_expert_pairs_above_policy_pairs(kind):
    expert = _damping_expert()
    learner = _learner(kind, expert)
    untrained = _learner(kind, expert)
    learner.train(1000)  # learning_starts > 1000: the generator acts uniformly at random
    obs, act, nxt, _, _ = learner.agent.buffer.sample_recent(1000, np.random.default_rng(1))
    d_expert = learner.probability(expert.obs, expert.actions, expert.next_obs)
    d_agent = learner.probability(obs, act, nxt)
    assert d_expert.mean() > d_agent.mean() + 0.3
    gap_before = untrained.probability(expert.obs, expert.actions, expert.next_obs).mean() - (
        untrained.probability(obs, act, nxt).mean()
    )
    assert abs(gap_before) < 0.1  # the separation is learnt, not an accident of initialisation


def test_reward_sees_env_actions_on_the_discriminators_scale():
    """Pendulum's torque box is [−2, 2]: SAC's ``reward_fn`` gets env units, D sees [−1, 1]."""
    learner = _learner("gail", _damping_expert(1))
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(8, 3)).astype(np.float32)
    a01 = rng.uniform(-1, 1, (8, 1)).astype(np.float32)
    nxt = rng.normal(size=(8, 3)).astype(np.float32)
    d = learner.probability(obs, a01, nxt).astype(np.float64)
    np.testing.assert_allclose(learner.reward(obs, 2.0 * a01, nxt), -np.log1p(-d), rtol=1e-5)


def test_gail_terminal_steps_earn_the_absorbing_states_value():
    learner = _learner("gail", _damping_expert(1))
    buf = learner.agent.buffer
    rng = np.random.default_rng(0)
    for k in range(4):
        buf.add(rng.normal(size=3), rng.uniform(-1, 1, 1), rng.normal(size=3), 0.0, k % 2 == 0)
    buf.sample(rng)  # a mini-batch as SAC scores it: rows and terminal flags
    rows = buf.batch
    obs, nxt = rows[:, buf.obs_slice], rows[:, buf.next_obs_slice]
    action = 2.0 * rows[:, buf.act_slice]
    done = rows[:, buf.terminated_col]
    assert 0 < done.sum() < len(done)
    with torch.no_grad():
        learner.disc.absorbing.fill_(1.5)
    d = learner.probability(obs, rows[:, buf.act_slice], nxt).astype(np.float64)
    tail = 0.99 / (1 - 0.99) * np.log1p(np.exp(1.5))  # γ/(1 − γ) · softplus(absorbing)
    np.testing.assert_allclose(
        learner.reward(obs, action, nxt, done > 0.5), -np.log1p(-d) + done * tail, rtol=1e-4
    )
    np.testing.assert_allclose(learner.reward(obs, action, nxt), -np.log1p(-d), rtol=1e-4)


def test_absorbing_logit_learns_which_side_terminates_more():
    torch.manual_seed(0)
    disc = Discriminator(2, 1, AdversarialConfig(hidden_sizes=(8,)))
    opt = torch.optim.Adam(disc.parameters(), 1e-2)
    x = torch.randn(64, 2)
    a = torch.zeros(64, 1)
    expert = PairBatch(x, a, x, (torch.arange(64) % 4 == 0).float())  # ends every 4th step
    agent = PairBatch(x, a, x, (torch.arange(64) % 16 == 0).float())  # every 16th
    for _ in range(300):
        loss, _, _ = discriminator_loss(disc, expert, agent)
        opt.zero_grad(), loss.backward(), opt.step()
    # the cross-entropy optimum of the absorbing logit: log(expert's share / agent's share) of
    # absorbing samples (16 of 64 + 16 rows, 4 of 64 + 4)
    expected = np.log((16 / 80) / (4 / 68))
    assert float(disc.absorbing.detach()) == pytest.approx(expected, abs=0.05)


def _soft_chain(n: int, gamma: float, reward: np.ndarray):
    """Soft value iteration on a chain with moves left/stay/right (clamped at the ends)."""
    nxt = np.clip(np.arange(n)[:, None] + np.array([-1, 0, 1])[None], 0, n - 1)  # (n, 3)
    v = np.zeros(n)
    for _ in range(2000):
        q = reward[:, None] + gamma * v[nxt]
        v = np.log(np.exp(q).sum(1))
    pi = np.exp(reward[:, None] + gamma * v[nxt] - v[:, None])
    return nxt, v, pi


def test_airl_shaping_recovers_the_soft_value_of_a_toy_chain():
    """With equal state marginals, the optimal AIRL discriminator has f = log π_E(a|s)
    = r(s) + γ V(s') − V(s); with a state-only g, f's decomposition fixes h = V + c."""
    n, gamma = 5, 0.9
    reward = np.array([0.0, 0.2, 0.0, -0.3, 1.0])
    nxt, v, pi = _soft_chain(n, gamma, reward)
    rng = np.random.default_rng(0)
    eye = np.eye(n, dtype=np.float32)

    def batch(policy: np.ndarray, size: int) -> PairBatch:
        s = rng.integers(n, size=size)
        a = np.array([rng.choice(3, p=policy[i]) for i in s])
        log_pi = np.full(size, np.log(1 / 3))  # the agent's (uniform) log π(a|s)
        return PairBatch(
            torch.from_numpy(eye[s]),
            torch.from_numpy(np.eye(3, dtype=np.float32)[a]),
            torch.from_numpy(eye[nxt[s, a]]),
            torch.zeros(size),
            torch.from_numpy(log_pi.astype(np.float32)),
        )

    expert, agent = batch(pi, 20_000), batch(np.full((n, 3), 1 / 3), 20_000)
    torch.manual_seed(0)
    cfg = AdversarialConfig(kind="airl", hidden_sizes=(), gamma=gamma, state_only=True)
    disc = Discriminator(n, 3, cfg)  # linear g(s), h(s) on one-hot states: lookup tables
    opt = torch.optim.Adam(disc.parameters(), 0.05)
    for _ in range(1500):
        loss, _, _ = discriminator_loss(disc, expert, agent)
        opt.zero_grad(), loss.backward(), opt.step()
    with torch.no_grad():
        h = disc.h(torch.from_numpy(eye)).squeeze(1).numpy()
        g = disc.g(torch.from_numpy(eye)).squeeze(1).numpy()
    assert np.ptp(v) > 0.8  # the potential has something to recover
    np.testing.assert_allclose(h - h.mean(), v - v.mean(), atol=0.08)
    np.testing.assert_allclose(g - g.mean(), reward - reward.mean(), atol=0.08)


def test_sample_recent_draws_only_the_newest_rows_across_the_wrap():
    from irltp_lite.rl.buffer import ReplayBuffer

    buf = ReplayBuffer(1, 1, capacity=8, batch_size=4)
    for k in range(11):  # rows 3..10 kept, the write position wrapped
        buf.add(np.array([k]), np.array([0.0]), np.array([k + 1]), float(k), k == 10)
    obs, _, nxt, reward, done = buf.sample_recent(500, np.random.default_rng(0), recent=3)
    assert set(obs[:, 0].tolist()) == {8.0, 9.0, 10.0}
    np.testing.assert_array_equal(nxt[:, 0], obs[:, 0] + 1)
    np.testing.assert_array_equal(reward, obs[:, 0])
    np.testing.assert_array_equal(done, obs[:, 0] == 10)
    everything = buf.sample_recent(500, np.random.default_rng(0))[0]
    assert set(everything[:, 0].tolist()) == set(map(float, range(3, 11)))
