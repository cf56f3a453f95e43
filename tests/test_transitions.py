"""Replaying expert demonstrations in HexNav3D-v0 reproduces their flights exactly."""

import numpy as np
import pytest

from irltp_lite.demos.experts import generate_experts
from irltp_lite.demos.transitions import concatenate, demo_env, expert_transitions, replay
from irltp_lite.errors import InvalidInputError


@pytest.fixture(scope="module")
def demos():
    return generate_experts(4, shape=(8, 8, 4), progress=False)


def test_replay_reproduces_the_expert_flight(demos):
    demo = demos[0]
    env = demo_env(demo, goal_radius=1.0)
    tr = replay(env, demo)
    assert len(tr) == len(demo.actions)  # same goal radius as the expert: the whole flight
    assert tr.terminated[-1] and not tr.terminated[:-1].any()
    np.testing.assert_allclose(env.unwrapped.pos, demo.positions[-1], atol=1e-6)
    np.testing.assert_array_equal(tr.obs[1:], tr.next_obs[:-1])
    np.testing.assert_allclose(tr.actions, demo.actions.astype(np.float32))


def test_expert_transitions_stack_episodes(demos):
    tr = expert_transitions(demos, demo_env)
    assert tr.n_episodes == sum(d.success for d in demos)
    starts = np.flatnonzero(tr.t == 0)
    np.testing.assert_array_equal(tr.episode[starts], np.arange(tr.n_episodes))
    assert tr.terminated.sum() == tr.n_episodes
    both = concatenate([tr, tr])
    assert both.n_episodes == 2 * tr.n_episodes and len(both) == 2 * len(tr)
    with pytest.raises(InvalidInputError):
        concatenate([])
