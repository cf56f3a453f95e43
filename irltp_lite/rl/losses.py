"""SAC's targets and losses as pure functions (Haarnoja et al. 2018; IRL-TP §3.3, Eq. 11–12).

Each is one line of the paper: `soft_bellman_target` (Eq. 12), `critic_loss` (the critics'
squared Bellman error), `actor_loss` (Eq. 11's policy objective), `temperature_loss` (the
automatic α tuning) and `polyak_update` (Alg. 1 line 22). `rl.sac_reference` and the fast
`rl.sac` both call them.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import torch


def soft_bellman_target(reward, done, gamma: float, q1_next, q2_next, logp_next, alpha):
    """Eq. 12: ``y = r + γ (1 − done) (min_i Q̄_i(s', a') − α log π(a'|s'))``, a' ~ π(·|s').

    Args:
        reward, done, q1_next, q2_next, logp_next: torch tensors or numpy arrays of shape (B,);
            ``done`` is 1 where s' is terminal (not merely truncated: no bootstrap there).
        gamma: discount γ.
        alpha: temperature α (float or 0-d tensor).

    Returns:
        The target y, shape (B,), same type as the inputs.
    """
    minimum = torch.minimum if isinstance(q1_next, torch.Tensor) else np.minimum
    return reward + gamma * (1.0 - done) * (minimum(q1_next, q2_next) - alpha * logp_next)


def critic_loss(q: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """``Σ_i ½ E[(Q_i(s, a) − y)²]`` over the critics (one optimiser trains both).

    Args:
        q: Q-values of each critic on the batch, shape (n_critics, B).
        target: the soft Bellman target y (no gradient), shape (B,).
    """
    return 0.5 * (q - target).square().mean(1).sum()


def actor_loss(logp_pi: torch.Tensor, q_pi: torch.Tensor, alpha: float) -> torch.Tensor:
    """Eq. 11 as a loss: ``E[α log π(ã|s) − min_i Q_i(s, ã)]`` with ã ~ π(·|s) reparameterised.

    Args:
        logp_pi: log π(ã|s), shape (B,).
        q_pi: each critic's Q(s, ã), shape (n_critics, B).
        alpha: temperature α (the value before this step's temperature update).
    """
    return (alpha * logp_pi - torch.amin(q_pi, 0)).mean()


def temperature_loss(log_alpha, logp_pi: torch.Tensor, target_entropy: float):
    """``J(log α) = −log α · (E[log π] + H̄)`` (SB3's form: the loss is on log α, not α).

    Its gradient ``−(E[log π] + H̄)`` does not vanish as α → 0 (the α-form's ``−α·(…)`` does),
    so α can recover, and log α keeps α > 0 without clipping; both forms stop where
    ``E[−log π] = H̄``.

    Args:
        log_alpha: log α (a tensor that requires grad, or a float).
        logp_pi: log π(ã|s) on the batch, shape (B,) (detached here).
        target_entropy: H̄, by default −|A|.
    """
    return -log_alpha * (float(logp_pi.detach().mean()) + target_entropy)


@torch.no_grad()
def polyak_update(
    params: Iterable[torch.Tensor], target_params: Iterable[torch.Tensor], tau: float
) -> None:
    """In place ``θ̄ ← τ θ + (1 − τ) θ̄`` (Alg. 1 line 22): τ = 0 keeps the target, τ = 1 copies θ."""
    for p, tp in zip(params, target_params, strict=True):
        tp.lerp_(p, tau)  # exact at both ends: lerp(θ̄, θ, 0) = θ̄ and lerp(θ̄, θ, 1) = θ
