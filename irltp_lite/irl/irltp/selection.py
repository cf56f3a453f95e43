"""Model-selection signals an IRL method has (DESIGN §4b): the likelihood of held-out
demonstrations under the policy, and the feature gap of Eq. 14. Neither flies the task, and
neither reads its success."""

from __future__ import annotations

import numpy as np
import torch

from irltp_lite.rl import SAC
from irltp_lite.rl.networks import squashed_gaussian_log_prob

ACTION_CLIP = 1e-3
"""Margin keeping normalised expert actions inside (−1, 1) before atanh: the expert's saturated
actions (exactly ±1) would otherwise dominate the mean through log(1 − tanh²u)."""


def demo_log_likelihood(agent: SAC, obs: np.ndarray, actions: np.ndarray) -> float:
    """Mean log π(a_E | s_E) of demonstration pairs under the agent's stochastic policy.

    Args:
        agent: the SAC agent whose actor is scored.
        obs: ``(N, obs_dim)`` observations of held-out demonstrations.
        actions: ``(N, act_dim)`` their actions in env units.

    Returns:
        The mean log-density per step (nats; higher is better).
    """
    a = (np.asarray(actions, np.float64) - agent.action_center) / agent.action_scale
    u = torch.as_tensor(
        np.arctanh(np.clip(a, -1 + ACTION_CLIP, 1 - ACTION_CLIP)), dtype=torch.float32
    )
    x = torch.as_tensor(np.asarray(obs, np.float32))
    with torch.no_grad():
        mu, log_std = agent.actor(x)
        eps = (u - mu) / log_std.exp()
        logp = squashed_gaussian_log_prob(u, eps, log_std, agent.log_scale_sum)
    return float(logp.mean())
