"""Solution to exercise 5."""

import dataclasses

import numpy as np

from irltp_lite.exercises.ablation import ALPHAS, CellCoverage, ablation_env
from irltp_lite.experiments.metrics import smoothness
from irltp_lite.rl import SAC

EXERCISES = ["entropy_ablation"]


def one_run(alpha, seed, config):
    env = CellCoverage(ablation_env(config))
    agent = SAC(env, dataclasses.replace(config.sac, alpha=alpha, seed=seed))
    agent.learn(config.train_steps, progress=False)
    flight = ablation_env(config)
    obs, info = flight.reset(seed=seed)
    states, actions, done = [], [], False
    while not done:
        states.append(obs)
        actions.append(agent.predict(obs, deterministic=True))
        obs, _, terminated, truncated, info = flight.step(actions[-1])
        done = terminated or truncated
    states = np.asarray(states)
    draws = agent.predict(np.repeat(states, config.samples, axis=0), deterministic=False)
    free = (~env.unwrapped.scenario.world.occupancy).sum()
    return {
        "success": float(info["success"]),
        "coverage": len(env.cells) / free,
        "action_spread": float(draws.reshape(len(states), config.samples, -1).std(axis=1).mean()),
        "action_jerk": smoothness(np.asarray(actions)),
        "final_alpha": agent.alpha,
    }


def entropy_ablation(config):
    return {
        name: [one_run(alpha, seed, config) for seed in config.seeds]
        for name, alpha in ALPHAS.items()
    }
