"""Checkpoints never change a SAC run: `learn` continues the episode in progress across calls,
`SAC.state_dict` holds that episode and `SAC.load_state_dict` replays it on a fresh env, so
``irltp train sac`` gives the same ``result.json`` for any ``--checkpoint-every`` (and none)."""

from __future__ import annotations

import json

import gymnasium
import pytest
import torch

from irltp_lite.cli import main
from irltp_lite.errors import InvalidInputError
from irltp_lite.rl import SAC, SACConfig

torch.set_num_threads(1)
CONFIG = SACConfig(hidden_sizes=(16, 16), batch_size=16, learning_starts=30, seed=3)


def _pendulum():
    return gymnasium.make("Pendulum-v1")  # 200-step episodes: chunks end mid-episode


def _weights(agent: SAC) -> list[torch.Tensor]:
    return [p.detach().clone() for p in agent.actor.parameters()]


def test_learn_in_chunks_equals_one_call():
    whole = SAC(_pendulum(), CONFIG).learn(450, progress=False)
    chunks = SAC(_pendulum(), CONFIG)
    for n in (7, 193, 1, 249):
        chunks.learn(n, progress=False)
    assert chunks.episode_returns == whole.episode_returns and len(whole.episode_returns) == 2
    assert (chunks.episode_length, chunks.episode_return) == (
        whole.episode_length,
        whole.episode_return,
    )
    assert all(torch.equal(a, b) for a, b in zip(_weights(chunks), _weights(whole), strict=True))


def test_saved_mid_episode_agent_continues_that_episode_on_a_fresh_env(tmp_path):
    whole = SAC(_pendulum(), CONFIG).learn(320, progress=False)
    first = SAC(_pendulum(), CONFIG).learn(260, progress=False)  # 60 steps into episode 2
    assert first.episode_length == 60
    first.save(tmp_path / "a.pt")
    resumed = SAC.load(tmp_path / "a.pt", env=_pendulum())
    assert resumed.episode_length == 60 and resumed.last_obs.tolist() == first.last_obs.tolist()
    resumed.learn(60, progress=False)
    assert resumed.episode_returns == whole.episode_returns
    assert resumed.episode_return == whole.episode_return
    assert all(torch.equal(a, b) for a, b in zip(_weights(resumed), _weights(whole), strict=True))


def test_state_dict_round_trip_in_memory_and_without_episode():
    agent = SAC(_pendulum(), CONFIG).learn(50, progress=False)
    twin = SAC(_pendulum(), CONFIG)
    twin.load_state_dict(agent.state_dict())
    assert twin.num_timesteps == 50 and twin.episode_length == 50
    plain = SAC(_pendulum(), CONFIG)
    plain.load_state_dict(agent.state_dict(), restore_episode=False)
    assert plain.last_obs is None and plain.episode_length == 0  # the next learn resets


def test_replay_that_misses_the_saved_observation_is_refused():
    agent = SAC(_pendulum(), CONFIG).learn(40, progress=False)
    state = agent.state_dict()
    state["episode"]["obs"] = state["episode"]["obs"] + 1.0
    with pytest.raises(InvalidInputError, match="does not reach the saved observation"):
        SAC(_pendulum(), CONFIG).load_state_dict(state)


TRAIN = "train sac --steps 400 --shape 4 4 3 --hidden 16,16 --batch-size 32".split()
TRAIN += "--learning-starts 50 --max-steps 60 --buffer-size 2000 --no-progress".split()


def test_checkpoint_every_20_300_or_none_gives_the_same_result(tmp_path):
    results = {}
    for every in (20, 300, 0):
        out = tmp_path / f"every{every}"
        assert main([*TRAIN, "--out", str(out), "--checkpoint-every", str(every)]) == 0
        results[every] = (out / "result.json").read_bytes()
        assert (out / "checkpoint.pt").exists() == (every > 0)
    assert results[20] == results[300] == results[0]
    assert json.loads(results[0])["episodes"] >= 5  # episodes do finish across chunks
