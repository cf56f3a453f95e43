"""The textbook MaxEnt passes (`irl.maxent_reference`) equal the fast kernels (`irl.maxent`)."""

from __future__ import annotations

import numpy as np
import pytest

from irltp_lite.geo.mdp import TabularMDP
from irltp_lite.geo.world import HexWorld
from irltp_lite.irl import maxent, maxent_reference


def hex_mdp(slip: float) -> TabularMDP:
    """A small hex world with an obstacle column (absorbing cells), a goal and slip."""
    world = HexWorld.from_obstacles((5, 4, 2), [(2, 1, 0), (2, 1, 1), (1, 2, 0)])
    mdp = TabularMDP.from_world(world, (4, 3, 1), slip=slip, features=False)
    start = np.where(mdp.absorbing, 0.0, 1.0)
    return TabularMDP(mdp.next_state, mdp.valid, mdp.terminal, start, slip)


@pytest.mark.parametrize("slip", [0.0, 0.25])
@pytest.mark.parametrize("gamma", [1.0, 0.9])
@pytest.mark.parametrize("causal", [True, False])
def test_soft_value_iteration_equals_reference(rng, slip, gamma, causal):
    mdp = hex_mdp(slip)
    reward = -rng.random((mdp.n_states, mdp.n_actions)) * 2
    fast = maxent.soft_value_iteration(mdp, reward, horizon=9, gamma=gamma, causal=causal)
    V, policy = maxent_reference.soft_value_iteration(mdp, reward, 9, gamma, causal)
    np.testing.assert_allclose(fast.V, V, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(fast.policy, policy, rtol=1e-10, atol=1e-12)
    assert np.all(V[:, mdp.absorbing] == 0.0) and np.all(policy[:, mdp.absorbing] == 0.0)


@pytest.mark.parametrize("slip", [0.0, 0.25])
@pytest.mark.parametrize("gamma", [1.0, 0.9])
def test_expected_svf_equals_reference(rng, slip, gamma):
    mdp = hex_mdp(slip)
    reward = -rng.random((mdp.n_states, mdp.n_actions))
    policy = maxent.soft_value_iteration(mdp, reward, horizon=11, gamma=gamma).policy
    fast = maxent.expected_svf(mdp, policy, gamma=gamma)
    state, state_action = maxent_reference.expected_svf(mdp, policy, gamma)
    np.testing.assert_allclose(fast.state, state, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(fast.state_action, state_action, rtol=1e-12, atol=1e-12)
    mass = mdp.start_dist.sum()
    assert state.sum() == pytest.approx(mass * sum(gamma**t for t in range(11)))


@pytest.mark.parametrize("slip", [0.0, 0.25])
def test_float32_kernels_equal_the_float64_reference(rng, slip):
    mdp = hex_mdp(slip)
    reward = -rng.random((mdp.n_states, mdp.n_actions)) * 3
    fast = maxent.soft_value_iteration(mdp, reward, horizon=10, dtype=np.float32)
    V, policy = maxent_reference.soft_value_iteration(mdp, reward, 10)
    assert fast.policy.dtype == np.float32
    np.testing.assert_allclose(fast.V, V, rtol=1e-5, atol=1e-4)
    np.testing.assert_allclose(fast.policy, policy, atol=2e-6)
    svf32 = maxent.expected_svf(mdp, fast.policy).state_action
    np.testing.assert_allclose(svf32, maxent_reference.expected_svf(mdp, policy)[1], atol=1e-4)


def test_state_reward_broadcasts_like_the_kernel(rng):
    mdp = hex_mdp(0.1)
    r_s = rng.normal(size=mdp.n_states)
    V, _ = maxent_reference.soft_value_iteration(mdp, r_s, 6)
    np.testing.assert_allclose(maxent.soft_value_iteration(mdp, r_s, horizon=6).V, V)
