"""Solution to exercise 5."""

import dataclasses

import numpy as np

from irltp_lite.exercises.ablation import ALPHAS, ReachEnv, exploration_grid
from irltp_lite.metrics import smoothness
from irltp_lite.rl import SAC

EXERCISES = ["entropy_ablation"]


def evaluate_agent(agent, config):
    env = ReachEnv()
    success, returns, smooth = [], [], []
    for k in range(config.eval_episodes):
        obs, _ = env.reset(seed=config.seed + 1000 + k)
        actions, total, done = [], 0.0, False
        while not done:
            action = agent.predict(obs, deterministic=True)
            actions.append(action)
            obs, reward, terminated, truncated, info = env.step(action)
            total += reward
            done = terminated or truncated
        success.append(info["success"])
        returns.append(total)
        smooth.append(smoothness(np.array(actions)))
    grid = exploration_grid()
    samples = agent.predict(np.repeat(grid, config.samples, axis=0), deterministic=False)
    spread = samples.reshape(len(grid), config.samples, -1).std(axis=1).mean()
    return {
        "success": float(np.mean(success)),
        "return": float(np.mean(returns)),
        "smoothness": float(np.mean(smooth)),
        "exploration": float(spread),
    }


def entropy_ablation(config):
    results = {}
    for name, alpha in ALPHAS.items():
        agent = SAC(ReachEnv(), dataclasses.replace(config.sac, alpha=alpha, seed=config.seed))
        agent.learn(config.train_steps, progress=False)
        results[name] = evaluate_agent(agent, config)
    return results
