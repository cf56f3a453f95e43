"""GAIL and AIRL with a PPO generator (`irltp_lite.irl.adversarial_ppo`) on Pendulum: PPO learns
from the discriminator's reward and never from the env's, the discriminator separates a known
expert from the generator, and AIRL's agent pairs are judged by the log-probability they were
sampled with."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.wrappers import RescaleAction

from irltp_lite.errors import InvalidInputError
from irltp_lite.irl.adversarial_ppo import OnPolicyAdversarial, ReturnScale
from irltp_lite.irl.discriminator import AdversarialConfig
from tests.test_adversarial import _damping_expert

N_STEPS = 256


def _env() -> gym.Env:
    return RescaleAction(gym.make("Pendulum-v1"), -1.0, 1.0)  # the damping expert's scale


def _learner(kind: str, expert, scale_rewards: bool = True, **config) -> OnPolicyAdversarial:
    torch.set_num_threads(1)
    cfg = AdversarialConfig(
        kind=kind, hidden_sizes=(32, 32), disc_steps=40, lr=1e-3, grad_penalty=10.0, **config
    )
    ppo = dict(n_steps=N_STEPS, batch_size=64, n_epochs=2, seed=0, device="cpu", verbose=0)
    return OnPolicyAdversarial(_env(), expert, cfg, ppo, scale_rewards=scale_rewards)


def _rows(x: np.ndarray) -> np.ndarray:
    """A rollout-buffer array as ``(steps, ...)``: PPO's update flattens the env axis away."""
    return x.reshape(N_STEPS, *x.shape[2:]) if x.ndim == 3 else x


def test_ppo_learns_from_the_discriminators_reward_alone(monkeypatch):
    """With a discriminator that pays 0, every reward PPO learns from is 0 but on the steps cut
    by Pendulum's 200-step limit (SB3's γ V(s_T) bootstrap); the env's own reward, −1 to −16 a
    step, is gone, and the advantages are recomputed from the new rewards."""
    learner = _learner("gail", _damping_expert(1))
    seen = []

    def zero(rollout):
        seen.append(rollout)
        return np.zeros(len(rollout["obs"]), np.float32)

    monkeypatch.setattr(learner, "relabel", zero)
    learner.train(2 * N_STEPS)
    buf = learner.model.rollout_buffer
    assert len(seen) == 2
    cut = (np.arange(N_STEPS) + N_STEPS + 1) % 200 == 0  # steps 256..511: the 400th is cut
    assert np.all(buf.rewards[~cut, 0] == 0.0)
    assert np.all(buf.rewards[cut, 0] != 0.0)
    assert seen[-1]["terminated"].sum() == 0  # a time limit is not a terminal step
    # the last rollout's next observations follow its observations, episode ends aside
    np.testing.assert_array_equal(
        seen[-1]["next_obs"][:-1][~cut[:-1]], _rows(buf.observations)[1:][~cut[:-1]]
    )
    # GAE (λ = 0.95, γ = 0.99) of the new rewards, not of the env's; the rollout's last value is
    # not kept, so only steps ≥ 150 before its end are compared ((γλ)^150 ≈ 1e-4)
    values, adv, last = buf.values[:, 0], np.zeros(N_STEPS - 1), 0.0
    for t in reversed(range(N_STEPS - 1)):
        go_on = 1.0 - buf.episode_starts[t + 1, 0]
        last = (
            buf.rewards[t, 0]
            + 0.99 * values[t + 1] * go_on
            - values[t]
            + 0.99 * 0.95 * go_on * last
        )
        adv[t] = last
    np.testing.assert_allclose(buf.advantages[:100, 0], adv[:100], atol=1e-3)


def _discounted_returns(rewards: np.ndarray, dones: np.ndarray, gamma: float) -> np.ndarray:
    out, ret = [], 0.0
    for r, done in zip(rewards, dones, strict=True):
        ret = gamma * ret + r
        out.append(ret)
        ret = 0.0 if done else ret
    return np.array(out)


def test_return_scale_divides_by_the_std_of_the_discounted_returns_seen():
    """Two rollouts, an episode ending inside each: the second is divided by the standard
    deviation of every discounted return so far, carried across the rollouts' boundary and
    restarted after each end, with no mean taken off."""
    rng = np.random.default_rng(0)
    rewards = rng.normal(3.0, 2.0, 50)
    dones = np.zeros(50, bool)
    dones[[12, 41]] = True
    scale = ReturnScale(0.9)
    first = scale(rewards[:30], dones[:30])
    second = scale(rewards[30:], dones[30:])
    returns = _discounted_returns(rewards, dones, 0.9)
    np.testing.assert_allclose(first, rewards[:30] / returns[:30].std(), rtol=1e-3)
    np.testing.assert_allclose(second, rewards[30:] / returns.std(), rtol=1e-3)


def test_ppo_learns_from_the_scaled_rewards(monkeypatch):
    """A discriminator paying 1 a step reaches PPO as 1 / std of its discounted returns (the
    episodes cut at Pendulum's 200 steps), time-limit bootstraps aside; unscaled, as 1."""
    cut = (np.arange(N_STEPS) + N_STEPS + 1) % 200 == 0
    for scaled, divisor in ((True, None), (False, 1.0)):
        learner = _learner("gail", _damping_expert(1), scale_rewards=scaled)
        monkeypatch.setattr(learner, "relabel", lambda r: np.ones(len(r["obs"]), np.float32))
        learner.train(2 * N_STEPS)
        if divisor is None:
            ends = (np.arange(2 * N_STEPS) + 1) % 200 == 0
            divisor = _discounted_returns(np.ones(2 * N_STEPS), ends, 0.99).std()
        rewards = learner.model.rollout_buffer.rewards[:, 0]
        np.testing.assert_allclose(rewards[~cut], 1.0 / divisor, rtol=1e-3)


@pytest.mark.parametrize("kind", ["gail", "airl"])
def test_discriminator_scores_the_expert_above_the_ppo_generator(kind):
    expert = _damping_expert()
    learner = _learner(kind, expert)
    learner.train(4 * N_STEPS)
    buf = learner.model.rollout_buffer
    obs, act = _rows(buf.observations), np.clip(_rows(buf.actions), -1, 1)
    nxt = np.roll(obs, -1, 0)
    d_expert = learner.probability(expert.obs, expert.actions, expert.next_obs)
    d_agent = learner.probability(obs[:-1], act[:-1], nxt[:-1])
    assert d_expert.mean() > d_agent.mean() + 0.3, (d_expert.mean(), d_agent.mean())
    assert len(learner.history["loss"]) == 4  # a round per rollout


def test_on_policy_airl_judges_agent_pairs_by_their_sampling_log_prob(monkeypatch):
    """The agent pairs' log π that enters AIRL's logit is the one PPO stored when it sampled them
    (the behaviour policy's), not a re-evaluation: the logit moves one for one with it."""
    learner = _learner("airl", _damping_expert(1))
    seen = []
    relabel = learner.relabel
    monkeypatch.setattr(learner, "relabel", lambda r: seen.append(r) or relabel(r))
    learner.train(N_STEPS)
    rollout = seen[0]
    stored = learner.model.rollout_buffer.log_probs[:, 0]
    np.testing.assert_array_equal(rollout["log_pi"], stored)
    shifted = {**rollout, "log_pi": rollout["log_pi"] + 1.0}
    for group in learner.optimizer.param_groups:  # the discriminator frozen between the two
        group["lr"] = 0.0
    r0 = learner.relabel(rollout)
    r1 = learner.relabel(shifted)
    np.testing.assert_allclose(r0 - r1, 1.0, atol=1e-3)  # AIRL's reward f − log π


def test_on_policy_learner_refuses_an_action_box_other_than_unit():
    with pytest.raises(InvalidInputError, match=r"\[-1, 1\] action box"):
        OnPolicyAdversarial(
            gym.make("Pendulum-v1"), _damping_expert(1), AdversarialConfig(), dict(n_steps=64)
        )
