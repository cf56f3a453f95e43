"""Swappable first-order optimisers for reward parameters (MaxEnt IRL, Eq. 10).

Each optimiser *minimises*: `step(theta, grad)` takes the gradient of the loss (for MaxEnt IRL the
negative log-likelihood, whose gradient is ``mu_pi - mu_E``, Eq. 10 with the sign flipped) and
returns the new parameters. Exponentiated gradient (Kivinen & Warmuth 1997) keeps positive
weights positive.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from irltp_lite.errors import InvalidInputError


@dataclass
class SGD:
    """Gradient descent with optional heavy-ball momentum.

    Attributes:
        lr: step size.
        momentum: momentum coefficient in ``[0, 1)``; 0 = plain gradient descent.
    """

    lr: float = 0.1
    momentum: float = 0.0
    _velocity: np.ndarray | None = field(default=None, init=False, repr=False)

    def step(self, theta: np.ndarray, grad: np.ndarray) -> np.ndarray:
        if self._velocity is None:
            self._velocity = np.zeros_like(theta)
        self._velocity = self.momentum * self._velocity - self.lr * grad
        return theta + self._velocity


@dataclass
class Adam:
    """Adam (Kingma & Ba 2015) with bias correction.

    Attributes:
        lr: step size.
        beta1, beta2: decay rates of the first and second moment estimates.
        eps: denominator floor.
    """

    lr: float = 0.05
    beta1: float = 0.9
    beta2: float = 0.999
    eps: float = 1e-8
    _m: np.ndarray | None = field(default=None, init=False, repr=False)
    _v: np.ndarray | None = field(default=None, init=False, repr=False)
    _t: int = field(default=0, init=False, repr=False)

    def step(self, theta: np.ndarray, grad: np.ndarray) -> np.ndarray:
        if self._m is None:
            self._m, self._v = np.zeros_like(theta), np.zeros_like(theta)
        self._t += 1
        self._m = self.beta1 * self._m + (1 - self.beta1) * grad
        self._v = self.beta2 * self._v + (1 - self.beta2) * grad**2
        m_hat = self._m / (1 - self.beta1**self._t)
        v_hat = self._v / (1 - self.beta2**self._t)
        return theta - self.lr * m_hat / (np.sqrt(v_hat) + self.eps)


@dataclass
class ExpGradient:
    """Exponentiated gradient: ``theta <- theta * exp(-lr * grad)``; needs ``theta > 0``.

    Attributes:
        lr: step size (in log-parameter units).
    """

    lr: float = 0.1

    def step(self, theta: np.ndarray, grad: np.ndarray) -> np.ndarray:
        if (theta <= 0).any():
            raise InvalidInputError("ExpGradient needs strictly positive parameters theta")
        return theta * np.exp(-self.lr * grad)


OPTIMIZERS = {"sgd": SGD, "adam": Adam, "eg": ExpGradient}


def make_optimizer(name: str, lr: float) -> SGD | Adam | ExpGradient:
    """An optimiser by name: ``"sgd"``, ``"adam"`` or ``"eg"`` (exponentiated gradient)."""
    if name not in OPTIMIZERS:
        raise InvalidInputError(f"unknown optimizer {name!r}; use one of {sorted(OPTIMIZERS)}")
    return OPTIMIZERS[name](lr=lr)
