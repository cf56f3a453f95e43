"""Soft Actor-Critic written plainly (CleanRL style): read this before `rl.sac`.

Haarnoja et al. 2018 as in IRL-TP §3.3 (Eq. 11–12, Alg. 1 lines 13–22). Two ``nn.Sequential``
critics and their targets, a Gaussian actor squashed by tanh (``torch.distributions.Normal``),
and log α trained by torch's Adam. `rl.sac` computes the same update faster (the two critics
fused into one batched matmul, pre-drawn noise, a scalar Adam for log α, a numpy actor for
acting); the tests copy weights from it into `ReferenceSAC`, feed both the same batch and noise
and hold the results equal.
"""

from __future__ import annotations

import copy
import math

import torch
from torch import nn
from torch.distributions import Normal

from irltp_lite.rl.losses import (
    actor_loss,
    critic_loss,
    polyak_update,
    soft_bellman_target,
    temperature_loss,
)
from irltp_lite.rl.networks import LOG_STD_MAX, LOG_STD_MIN


def mlp(sizes: list[int]) -> nn.Sequential:
    """Linear layers with ReLU between them (none after the last)."""
    layers: list[nn.Module] = []
    for i, (n_in, n_out) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        layers.append(nn.Linear(n_in, n_out))
        if i < len(sizes) - 2:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


class Actor(nn.Module):
    """π(a|s): ``u ~ N(mean(s), std(s))``, ``a = tanh(u)`` in (−1, 1)^A."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: tuple[int, ...]) -> None:
        super().__init__()
        self.trunk = nn.Sequential(*mlp([obs_dim, *hidden]), nn.ReLU())
        self.fc_mean = nn.Linear(hidden[-1], act_dim)
        self.fc_logstd = nn.Linear(hidden[-1], act_dim)

    def sample(self, obs: torch.Tensor, noise: torch.Tensor, log_scale_sum: float):
        """Reparameterised ``(a, log π(a|s))`` from standard-normal ``noise`` (B, A).

        ``log π`` is the density of the env-space action ``center + scale·a``: the Gaussian's
        log-density minus the tanh Jacobian ``log(1 − tanh²u)`` minus ``Σ log scale``.
        """
        h = self.trunk(obs)
        mean, log_std = self.fc_mean(h), self.fc_logstd(h).clamp(LOG_STD_MIN, LOG_STD_MAX)
        normal = Normal(mean, log_std.exp())
        u = mean + log_std.exp() * noise  # = normal.rsample() with this noise
        a = torch.tanh(u)
        # log(1 − tanh²u), in the form that stays finite when tanh(u) rounds to ±1.
        log_jacobian = 2.0 * (math.log(2.0) - u - nn.functional.softplus(-2.0 * u))
        logp = (normal.log_prob(u) - log_jacobian).sum(1) - log_scale_sum
        return a, logp


class ReferenceSAC:
    """The networks, optimisers and one `update` of SAC, nothing else.

    Args:
        obs_dim, act_dim: sizes of the observation and of the action.
        hidden: hidden widths of the actor and of each critic.
        lr: Adam learning rate of all three optimisers.
        gamma, tau: discount and Polyak coefficient.
        alpha: initial temperature.
        target_entropy: H̄ of the temperature loss; None fixes α.
        log_scale_sum: Σ log(scale) of the affine map from (−1, 1)^A to the env's action box.
    """

    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        hidden: tuple[int, ...],
        *,
        lr: float,
        gamma: float,
        tau: float,
        alpha: float,
        target_entropy: float | None,
        log_scale_sum: float = 0.0,
    ) -> None:
        self.gamma, self.tau, self.log_scale_sum = gamma, tau, log_scale_sum
        self.actor = Actor(obs_dim, act_dim, hidden)
        self.qf1 = mlp([obs_dim + act_dim, *hidden, 1])
        self.qf2 = mlp([obs_dim + act_dim, *hidden, 1])
        self.qf1_target, self.qf2_target = copy.deepcopy(self.qf1), copy.deepcopy(self.qf2)
        self.q_optimizer = torch.optim.Adam([*self.qf1.parameters(), *self.qf2.parameters()], lr)
        self.actor_optimizer = torch.optim.Adam(self.actor.parameters(), lr)
        self.log_alpha = torch.tensor(math.log(alpha), dtype=torch.float64, requires_grad=True)
        self.a_optimizer = torch.optim.Adam([self.log_alpha], lr)
        self.target_entropy = target_entropy

    def q_values(self, critics: tuple[nn.Module, nn.Module], obs, action) -> torch.Tensor:
        """Both critics' Q(s, a), stacked to shape (2, B)."""
        x = torch.cat([obs, action], 1)
        return torch.stack([critics[0](x).squeeze(1), critics[1](x).squeeze(1)])

    def update(self, obs, action, reward, next_obs, done, noise) -> dict[str, float]:
        """One gradient step in the order of Alg. 1 (lines 13–22).

        Args:
            obs, next_obs: (B, obs_dim); action: (B, A) squashed into (−1, 1).
            reward, done: (B,); ``done`` is 1 where s' is terminal.
            noise: (2, B, A) standard normals, ``noise[0]`` for ã ~ π(·|s) and ``noise[1]``
                for a' ~ π(·|s').

        Returns:
            The critic, actor and temperature losses and the new α.
        """
        alpha = float(
            self.log_alpha.detach().exp()
        )  # the α before this step serves all three losses
        a_pi, logp_pi = self.actor.sample(obs, noise[0], self.log_scale_sum)
        with torch.no_grad():  # Eq. 12 with the target critics
            a_next, logp_next = self.actor.sample(next_obs, noise[1], self.log_scale_sum)
            q_next = self.q_values((self.qf1_target, self.qf2_target), next_obs, a_next)
            y = soft_bellman_target(
                reward, done, self.gamma, q_next[0], q_next[1], logp_next, alpha
            )
        qf_loss = critic_loss(self.q_values((self.qf1, self.qf2), obs, action), y)
        self.q_optimizer.zero_grad()
        qf_loss.backward()
        self.q_optimizer.step()
        for online, target in ((self.qf1, self.qf1_target), (self.qf2, self.qf2_target)):
            polyak_update(online.parameters(), target.parameters(), self.tau)

        # The actor's loss uses the critics just updated; only the actor's weights step.
        pi_loss = actor_loss(logp_pi, self.q_values((self.qf1, self.qf2), obs, a_pi), alpha)
        self.actor_optimizer.zero_grad()
        pi_loss.backward()
        self.actor_optimizer.step()

        alpha_loss = torch.zeros(())
        if self.target_entropy is not None:
            alpha_loss = temperature_loss(self.log_alpha, logp_pi, self.target_entropy)
            self.a_optimizer.zero_grad()
            alpha_loss.backward()
            self.a_optimizer.step()
        return {
            "critic_loss": float(qf_loss.detach()),
            "actor_loss": float(pi_loss.detach()),
            "alpha_loss": float(alpha_loss.detach()),
            "alpha": float(self.log_alpha.detach().exp()),
        }
