"""Every env id makes in a fresh process that has not imported irltp_lite, with its time limit."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from irltp_lite.envs import ENV_IDS, MAKE_IDS, MAX_EPISODE_STEPS

PROBE = """
import json, sys
import gymnasium as gym
assert not any(m.startswith("irltp_lite") for m in sys.modules), "imported too early"
env = gym.make(sys.argv[1])
obs, _ = env.reset(seed=0)
print(json.dumps({"id": env.spec.id, "max_episode_steps": env.spec.max_episode_steps,
                  "obs": list(obs.shape), "in_bounds": bool(env.observation_space.contains(obs))}))
"""


@pytest.mark.parametrize("make_id", MAKE_IDS)
def test_gym_make_in_a_fresh_process(make_id):
    out = subprocess.run(
        [sys.executable, "-c", PROBE, make_id], check=True, capture_output=True, text=True
    ).stdout
    got = json.loads(out.strip().splitlines()[-1])
    env_id = make_id.split(":", 1)[1]
    assert got["id"] == env_id and env_id in ENV_IDS
    assert got["max_episode_steps"] == MAX_EPISODE_STEPS[env_id] and got["in_bounds"]


def test_time_limit_matches_the_env_default_and_follows_max_steps():
    import gymnasium as gym

    env = gym.make("irltp_lite/HexNav3D-v0", density="simple")
    assert env.spec.max_episode_steps == env.unwrapped.max_steps == 500
    longer = gym.make(
        "irltp_lite/HexNav3DDiscrete-v0", density="simple", max_steps=300, max_episode_steps=300
    )
    assert longer.spec.max_episode_steps == longer.unwrapped.max_steps == 300
