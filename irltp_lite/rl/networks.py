"""SAC networks: a tanh-squashed Gaussian actor and twin critics fused into one ensemble.

Haarnoja et al. 2018 (Soft Actor-Critic, App. C) and the IRL-TP paper §3.3: the actor outputs a
Gaussian whose sample goes through tanh; two critics Q_ψ1, Q_ψ2 give the clipped double-Q estimate.
Here the two critics are stacked weights evaluated with one batched matmul per layer.
"""

from __future__ import annotations

import math
from itertools import pairwise

import numpy as np
import torch
from torch import nn

LOG_STD_MIN = -20.0
LOG_STD_MAX = 2.0
_HALF_LOG_2PI = 0.5 * math.log(2.0 * math.pi)
_LOG_2 = math.log(2.0)


def squashed_gaussian_log_prob(
    u: torch.Tensor, eps: torch.Tensor, log_std: torch.Tensor, log_scale_sum: float
) -> torch.Tensor:
    """log π(a|s) of ``a = scale · tanh(u) + center`` with ``u = mu + std · eps``.

    Args:
        u: pre-tanh sample, shape (B, A). Keep it: recovering it with atanh(a) is wrong once tanh
            saturates (ray#14878).
        eps: the standard-normal noise that produced ``u``, shape (B, A); ``(u - mu)/std = eps``.
        log_std: log standard deviation, shape (B, A).
        log_scale_sum: Σ log(scale) of the affine map to the env's Box bounds.

    Returns:
        log-density of the env-space action, shape (B,).
    """
    # log N(u; mu, σ) = Σ −ε²/2 − log σ − log(2π)/2, with ε = (u − mu)/σ.
    # Change of variables a = tanh(u): log|da/du| = log(1 − tanh²u) = 2(log 2 − u − softplus(−2u)),
    # written this way so that it stays finite when tanh(u) rounds to ±1 (try deriving it).
    # Both in one elementwise expression and one sum (fewer ops on the hot path).
    per_dim = 2.0 * (u + nn.functional.softplus(-2.0 * u)) - 0.5 * eps.square() - log_std
    const = u.shape[-1] * (_HALF_LOG_2PI + 2.0 * _LOG_2) + log_scale_sum
    return per_dim.sum(-1) - const


class SquashedGaussianActor(nn.Module):
    """π_φ(a|s): an MLP giving (mu, log σ); ``a = tanh(mu + σ·ε)`` in (−1, 1)^A.

    Args:
        obs_dim: observation size.
        act_dim: action size A.
        hidden_sizes: hidden layer widths (ReLU).
    """

    def __init__(self, obs_dim: int, act_dim: int, hidden_sizes: tuple[int, ...]) -> None:
        super().__init__()
        sizes = (obs_dim, *hidden_sizes)
        self.trunk = nn.ModuleList(nn.Linear(i, o) for i, o in pairwise(sizes))
        # One head for mu and log σ together: one matmul instead of two.
        self.head = nn.Linear(sizes[-1], 2 * act_dim)
        self.act_dim = act_dim

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Gaussian parameters.

        Args:
            obs: shape (B, obs_dim).

        Returns:
            ``(mu, log_std)``, each (B, A); log σ clamped to [−20, 2].
        """
        h = obs
        for layer in self.trunk:
            h = layer(h).relu_()
        mu, log_std = self.head(h).split(self.act_dim, dim=-1)
        return mu, log_std.clamp(LOG_STD_MIN, LOG_STD_MAX)

    def sample(
        self, obs: torch.Tensor, eps: torch.Tensor, log_scale_sum: float
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Reparameterised sample and its log-prob (Eq. 11's entropy term).

        Args:
            obs: shape (B, obs_dim).
            eps: standard-normal noise, shape (B, A).
            log_scale_sum: Σ log(scale) of the map to the env's bounds.

        Returns:
            ``(a, logp)``: squashed action in (−1, 1), shape (B, A), and log π of the env-space
            action, shape (B,).
        """
        mu, log_std = self(obs)
        u = mu + log_std.exp() * eps
        return torch.tanh(u), squashed_gaussian_log_prob(u, eps, log_std, log_scale_sum)

    def numpy_weights(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """``(W.T, b)`` of every layer as numpy arrays sharing memory with the parameters (CPU).

        The optimiser updates parameters in place, so on CPU these views stay current without a
        copy; on another device the caller must refresh them after each update.
        """
        layers = [*self.trunk, self.head]
        return [
            (lay.weight.detach().cpu().numpy().T, lay.bias.detach().cpu().numpy()) for lay in layers
        ]


class EnsembleLinear(nn.Module):
    """``n`` independent linear layers applied with one batched matmul: (n, B, in) → (n, B, out).

    Initialised like ``nn.Linear`` (uniform in ±1/sqrt(in)), member by member.
    """

    def __init__(self, n: int, in_features: int, out_features: int) -> None:
        super().__init__()
        bound = 1.0 / math.sqrt(in_features)
        self.weight = nn.Parameter(
            torch.empty(n, in_features, out_features).uniform_(-bound, bound)
        )
        self.bias = nn.Parameter(torch.empty(n, 1, out_features).uniform_(-bound, bound))

    def forward(self, x: torch.Tensor, detach: bool = False) -> torch.Tensor:
        """Apply the n layers; ``detach=True`` blocks gradients to the weights (not to ``x``)."""
        w, b = (self.weight.detach(), self.bias.detach()) if detach else (self.weight, self.bias)
        if x.dim() == 2:  # shared input (B, in): broadcast over the n members, no copy
            x = x.expand(len(w), -1, -1)
        return torch.baddbmm(b, x, w)


class TwinCritic(nn.Module):
    """Q_ψ1 and Q_ψ2 (clipped double-Q) as a two-member ensemble MLP.

    Args:
        obs_dim: observation size.
        act_dim: action size A.
        hidden_sizes: hidden widths of each critic (ReLU).
    """

    def __init__(
        self, obs_dim: int, act_dim: int, hidden_sizes: tuple[int, ...], n: int = 2
    ) -> None:
        super().__init__()
        sizes = (obs_dim + act_dim, *hidden_sizes, 1)
        self.layers = nn.ModuleList(EnsembleLinear(n, i, o) for i, o in pairwise(sizes))

    def forward(self, obs_act: torch.Tensor, detach: bool = False) -> torch.Tensor:
        """Q-values of both critics.

        Args:
            obs_act: concatenated ``[obs, a]`` with ``a`` the squashed action, shape (B, obs+A).
            detach: no gradients to the critics' weights (for the actor loss: no deep copy, no
                ``requires_grad`` toggling).

        Returns:
            shape (2, B): ``Q[i, b]`` of critic i.
        """
        h = obs_act
        last = len(self.layers) - 1
        for k, layer in enumerate(self.layers):
            h = layer(h, detach)
            if k < last:
                h = h.relu_()  # in place: baddbmm's backward needs its inputs, not its output
        return h.squeeze(-1)
