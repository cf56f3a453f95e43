"""Behaviour cloning (Pomerleau 1991; Bain & Sammut 1995), the BC row of the IRL-TP paper's
Tables 1–2: supervised regression of the expert's actions on its observations.

The policy is a deterministic MLP ``a = tanh(MLP(s))`` in the env's normalised action box
[-1, 1]^A, fitted by mean squared error on expert pairs ``(s_E, a_E)``
(`irltp_lite.demos.transitions.expert_transitions`). Nothing corrects the compounding of its errors
once it drifts off the expert's states (the distribution shift the paper blames for BC's
collisions, §4).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
import torch
from torch import nn

from irltp_lite.errors import DivergenceError, InvalidInputError


@dataclass(frozen=True)
class BCConfig:
    """Hyper-parameters of behaviour cloning."""

    hidden_sizes: tuple[int, ...] = (128, 128)
    """Hidden layer widths of the policy MLP (ReLU)."""
    lr: float = 1e-3
    """Adam learning rate."""
    epochs: int = 30
    """Passes over the expert pairs."""
    batch_size: int = 256
    """Mini-batch size."""
    weight_decay: float = 0.0
    """Adam L2 weight decay."""
    seed: int = 0
    """Seed of the initialisation and of the shuffling."""

    def __post_init__(self) -> None:
        if self.epochs < 1 or self.batch_size < 1 or not self.lr > 0:
            raise InvalidInputError(
                f"BCConfig: epochs, batch_size and lr must be positive, got {self.epochs}, "
                f"{self.batch_size}, {self.lr}"
            )
        if not self.hidden_sizes or min(self.hidden_sizes) < 1:
            raise InvalidInputError(
                f"BCConfig.hidden_sizes must be positive, got {self.hidden_sizes}"
            )


class BCPolicy:
    """A deterministic tanh-MLP policy fitted to expert pairs.

    Args:
        obs_dim: observation size D.
        act_dim: action size A.
        config: hyper-parameters.
    """

    def __init__(self, obs_dim: int, act_dim: int, config: BCConfig = BCConfig()):
        self.config, self.obs_dim, self.act_dim = config, int(obs_dim), int(act_dim)
        sizes = (self.obs_dim, *config.hidden_sizes, self.act_dim)
        with torch.random.fork_rng(devices=[]):  # seeded, without touching the global RNG
            torch.manual_seed(config.seed)
            layers: list[nn.Module] = []
            for i, (n_in, n_out) in enumerate(pairwise(sizes)):
                layers.append(nn.Linear(n_in, n_out))
                layers.append(nn.ReLU() if i < len(sizes) - 2 else nn.Tanh())
            self.net = nn.Sequential(*layers)
        self._rng = np.random.default_rng(config.seed)
        self._refresh_numpy()

    def _refresh_numpy(self) -> None:
        linears = [m for m in self.net if isinstance(m, nn.Linear)]
        self._np = [
            (m.weight.detach().numpy().T.copy(), m.bias.detach().numpy().copy()) for m in linears
        ]

    def fit(
        self,
        obs: np.ndarray,
        actions: np.ndarray,
        *,
        epochs: int | None = None,
        callback: Callable[[int, float], bool | None] | None = None,
    ) -> list[float]:
        """Minimise ``mean ‖π(s_E) − a_E‖²`` over the expert pairs.

        Args:
            obs: ``(N, D)`` expert observations.
            actions: ``(N, A)`` expert actions in [-1, 1].
            epochs: passes (default ``config.epochs``).
            callback: ``callback(epoch, mean_loss)`` after each epoch; ``False`` stops.

        Returns:
            The mean training loss of each epoch.
        """
        x = torch.as_tensor(np.asarray(obs, dtype=np.float32))
        y = torch.as_tensor(np.clip(np.asarray(actions, dtype=np.float32), -1.0, 1.0))
        if x.ndim != 2 or x.shape[1] != self.obs_dim or y.shape != (len(x), self.act_dim):
            raise InvalidInputError(
                f"BCPolicy.fit: obs {tuple(x.shape)} / actions {tuple(y.shape)} do not match "
                f"(N, {self.obs_dim}) / (N, {self.act_dim})"
            )
        cfg = self.config
        opt = torch.optim.Adam(self.net.parameters(), cfg.lr, weight_decay=cfg.weight_decay)
        losses: list[float] = []
        for epoch in range(epochs or cfg.epochs):
            order = torch.from_numpy(self._rng.permutation(len(x)))
            total = 0.0
            for start in range(0, len(x), cfg.batch_size):
                idx = order[start : start + cfg.batch_size]
                loss = (self.net(x[idx]) - y[idx]).square().sum(1).mean()
                opt.zero_grad(set_to_none=True)
                loss.backward()
                opt.step()
                total += float(loss.detach()) * len(idx)
            losses.append(total / len(x))
            if not np.isfinite(losses[-1]):
                raise DivergenceError(f"behaviour-cloning loss is not finite at epoch {epoch}")
            self._refresh_numpy()
            if callback is not None and callback(epoch, losses[-1]) is False:
                break
        return losses

    def predict(self, obs: np.ndarray) -> np.ndarray:
        """Action ``(A,)`` (or ``(N, A)``) in [-1, 1]: a numpy forward pass (no torch overhead)."""
        h = np.asarray(obs, dtype=np.float32)
        for w, b in self._np[:-1]:
            h = np.maximum(h @ w + b, 0.0)
        w, b = self._np[-1]
        return np.tanh(h @ w + b)
