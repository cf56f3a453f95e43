"""Adam on one Python float: the temperature's optimiser in `rl.sac` (Kingma & Ba 2015).

`rl.sac_reference` trains log α with ``torch.optim.Adam`` instead; the two agree to ~1e-12.
"""

from __future__ import annotations

import math


class ScalarAdam:
    """Adam (Kingma & Ba 2015, torch's defaults β = (0.9, 0.999), ε = 1e-8) on one Python float.

    ``state`` holds the moments and the step count (saved with the agent).
    """

    def __init__(self, lr: float, betas: tuple[float, float] = (0.9, 0.999), eps: float = 1e-8):
        self.lr, self.betas, self.eps = lr, betas, eps
        self.state = {"m": 0.0, "v": 0.0, "t": 0}

    def step(self, x: float, grad: float) -> float:
        """Return x after one Adam step along ``grad`` (dLoss/dx)."""
        b1, b2 = self.betas
        st = self.state
        st["t"] += 1
        st["m"] = b1 * st["m"] + (1 - b1) * grad
        st["v"] = b2 * st["v"] + (1 - b2) * grad * grad
        denom = math.sqrt(st["v"]) / math.sqrt(1 - b2 ** st["t"]) + self.eps
        return x - self.lr / (1 - b1 ** st["t"]) * st["m"] / denom
