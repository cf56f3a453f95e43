"""GAIL and AIRL (`irltp_lite.irl.adversarial`) on tasks whose answer is known: the discriminator
separates a known expert from the agent on Pendulum, the reward sees actions on the
discriminator's scale, terminal steps earn the absorbing state's value, and AIRL's shaping term
recovers the soft value (the potential) of a toy chain up to a constant."""

import gymnasium as gym
import numpy as np
import pytest
import torch

from irltp_lite.demos.transitions import Transitions
from irltp_lite.irl.adversarial import AdversarialImitation, policy_log_prob
from irltp_lite.irl.discriminator import (
    AdversarialConfig,
    Discriminator,
    PairBatch,
    absorbing_logits,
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


def _learner(kind: str, expert: Transitions, policy_term: bool = True) -> AdversarialImitation:
    torch.set_num_threads(1)
    cfg = AdversarialConfig(
        kind=kind,
        policy_term=policy_term,
        hidden_sizes=(32, 32),
        round_steps=200,
        disc_steps=40,
        lr=1e-3,
        grad_penalty=10.0,
        seed=0,
    )
    sac = SACConfig(hidden_sizes=(16, 16), learning_starts=5000, buffer_size=5000, seed=0)
    return AdversarialImitation(gym.make("Pendulum-v1"), expert, cfg, sac)


@pytest.mark.parametrize(("kind", "policy_term"), [("gail", True), ("airl", True), ("airl", False)])
def test_discriminator_scores_expert_pairs_above_policy_pairs(kind, policy_term):
    expert = _damping_expert()
    learner = _learner(kind, expert, policy_term)
    untrained = _learner(kind, expert, policy_term)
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


@pytest.mark.parametrize("policy_term", [True, False])
def test_airls_logit_subtracts_log_pi_only_with_the_policy_term(policy_term):
    """AIRL's D = exp f / (exp f + π(a|s)), i.e. logit f − log π(a|s); without the policy term
    (``policy_term=False``) D = σ(f)."""
    learner = _learner("airl", _damping_expert(1), policy_term)
    rng = np.random.default_rng(0)
    obs, nxt = (rng.normal(size=(8, 3)).astype(np.float32) for _ in range(2))
    act = rng.uniform(-0.9, 0.9, (8, 1)).astype(np.float32)
    t = [torch.as_tensor(x) for x in (obs, act, nxt)]
    with torch.no_grad():
        log_pi = policy_log_prob(learner.agent.actor, t[0], t[1])
        logit = learner.disc.f(*t) - (log_pi if policy_term else 0.0)
    assert np.ptp(log_pi.numpy()) > 0.01  # the two forms differ on these pairs
    np.testing.assert_allclose(
        learner.probability(obs, act, nxt), torch.sigmoid(logit).numpy(), rtol=1e-5
    )


def _goal_if_first_column_positive(obs: np.ndarray) -> np.ndarray:
    return np.asarray(obs)[:, 0] > 0


@pytest.mark.parametrize(("kind", "airl_reward"), [("gail", "f"), ("airl", "f"), ("airl", "logit")])
def test_terminal_steps_earn_their_absorbing_states_value(kind, airl_reward):
    """GAIL's reward is ``softplus(logit)`` and its absorbing tail ``γ/(1 − γ) softplus(a_k)``;
    AIRL's is ``f`` (or ``f − log π``) and its tail ``γ/(1 − γ) a_k``, with ``h`` of the terminal
    state 0; k is the absorbing state the goal sensor names (at the goal or not): without the
    tail a negative AIRL reward pays the generator to crash."""
    learner = _learner(kind, _damping_expert(1))
    learner.config = AdversarialConfig(**{**learner.config.__dict__, "airl_reward": airl_reward})
    learner.goal_sensor = _goal_if_first_column_positive
    buf = learner.agent.buffer
    rng = np.random.default_rng(0)
    for k in range(8):
        nxt = np.array([(-1.0) ** (k // 2), *rng.normal(size=2)])
        buf.add(rng.normal(size=3), rng.uniform(-1, 1, 1), nxt, 0.0, k % 2 == 0)
    rows = buf.data[:8]
    obs, nxt = rows[:, buf.obs_slice], rows[:, buf.next_obs_slice]
    action = 2.0 * rows[:, buf.act_slice]
    done = rows[:, buf.terminated_col]
    at_goal = nxt[:, 0] > 0
    assert {(True, True), (True, False)} <= set(zip(done > 0.5, at_goal, strict=True))
    logits = np.array([-1.5, 2.0])  # ABSORBING = ("other", "goal")
    with torch.no_grad():
        learner.disc.absorbing.copy_(torch.as_tensor(logits))
    t = [torch.as_tensor(x, dtype=torch.float32) for x in (obs, rows[:, buf.act_slice], nxt, done)]
    with torch.no_grad():
        if kind == "gail":
            per_step = torch.nn.functional.softplus(learner.disc.f(*t)).numpy()
            value = np.log1p(np.exp(logits))  # softplus of each absorbing logit
        else:
            per_step = learner.disc.f(*t).numpy()
            if airl_reward == "logit":
                per_step = per_step - policy_log_prob(learner.agent.actor, t[0], t[1]).numpy()
            value = logits
    tail = 0.99 / (1 - 0.99) * value[at_goal.astype(int)]
    np.testing.assert_allclose(
        learner.reward(obs, action, nxt, done > 0.5), per_step + done * tail, rtol=1e-4, atol=1e-3
    )
    if kind == "gail":  # no terminal flags: every pair counts as non-terminal
        d = learner.probability(obs, rows[:, buf.act_slice], nxt).astype(np.float64)
        np.testing.assert_allclose(learner.reward(obs, action, nxt), -np.log1p(-d), rtol=1e-4)


def test_absorbing_logits_are_the_optimum_of_free_logits_trained_on_the_dac_loss():
    """Free logits, one per absorbing state, trained by SGD on DAC's cross-entropy (one absorbing
    sample per terminal pair on either side) converge to `absorbing_logits` of the counts (up to
    its half-count smoothing); a state one side never reaches keeps a finite logit."""
    size = 640
    expert_ends, agent_ends = np.array([40.0, 160.0]), np.array([200.0, 40.0])
    free = torch.zeros(2, requires_grad=True)
    opt = torch.optim.Adam([free], 5e-2)
    bce = torch.nn.functional.binary_cross_entropy_with_logits
    for _ in range(3000):
        loss = 0.0
        for ends, label in ((expert_ends, 1.0), (agent_ends, 0.0)):
            n = torch.as_tensor(ends, dtype=torch.float32)
            per_sample = bce(free, torch.full((2,), label), reduction="none")
            loss = loss + (n * per_sample).sum() / (size + n.sum())
        opt.zero_grad(), loss.backward(), opt.step()
    logits = absorbing_logits((expert_ends, size), (agent_ends, size))
    np.testing.assert_allclose(free.detach().numpy(), logits, atol=0.02)
    assert logits[1] > 0 > logits[0]  # the expert ends at the goal more often, the agent elsewhere
    never = absorbing_logits((np.array([0.0, 30.0]), size), (np.array([50.0, 0.0]), size))
    assert np.isfinite(never).all() and never[0] < -4 and never[1] > 3


def test_a_discriminator_round_sets_the_absorbing_logits_from_both_sides_counts():
    """After a round, `Discriminator.absorbing` holds `absorbing_logits` of the expert set's and
    the sampled agent pairs' terminal counts; with no goal sensor there is one absorbing state."""
    expert = _damping_expert(1)
    expert.terminated[::50] = True  # 4 expert terminal pairs of 200
    learner = _learner("gail", expert)
    buf, rng = learner.agent.buffer, np.random.default_rng(0)
    for k in range(100):
        buf.add(rng.normal(size=3), rng.uniform(-1, 1, 1), rng.normal(size=3), 0.0, k % 5 == 0)
    learner.agent.num_timesteps = 100  # the agent flew all of them
    learner.update_discriminator()
    n = learner.config.disc_steps * learner.config.batch_size
    got = learner.disc.absorbing.numpy()
    # the agent ends 20 % of its pairs (sampled, so within a few points), all into "other"
    for share in (0.17, 0.23):
        bound = absorbing_logits((np.array([4.0, 0.0]), 200), (np.array([share * n, 0.0]), n))
        assert (got[0] <= bound[0]) if share < 0.2 else (got[0] >= bound[0])
    expected_goal = absorbing_logits((np.array([4.0, 0.0]), 200), (np.array([0.2 * n, 0.0]), n))
    assert got[1] == pytest.approx(expected_goal[1], abs=0.05)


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


def test_the_agent_side_never_holds_expert_pairs_prefilled_into_the_buffer():
    """With the expert initialisation the generator's buffer starts with the expert's pairs; the
    discriminator's agent side draws only the transitions the agent flew itself."""
    expert = _damping_expert(1)
    learner = _learner("gail", expert)
    buf, rng = learner.agent.buffer, np.random.default_rng(0)
    for _ in range(300):  # prefilled "expert" rows, every one terminal
        buf.add(rng.normal(size=3), rng.uniform(-1, 1, 1), rng.normal(size=3), 0.0, True)
    for _ in range(20):  # the agent's own flight, never terminal
        buf.add(rng.normal(size=3), rng.uniform(-1, 1, 1), rng.normal(size=3), 0.0, False)
    learner.agent.num_timesteps = 20
    learner.update_discriminator()
    n = learner.config.disc_steps * learner.config.batch_size
    none = absorbing_logits((np.zeros(2), len(expert)), (np.zeros(2), n))
    np.testing.assert_allclose(learner.disc.absorbing.numpy(), none, rtol=1e-6)
