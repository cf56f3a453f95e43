"""Hyper-parameters of the minimal SAC (Haarnoja et al. 2018; IRL-TP paper §3.3, Eq. 11–12)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from irltp_lite.errors import InvalidInputError


@dataclass(frozen=True)
class SACConfig:
    """SAC hyper-parameters; defaults follow stable-baselines3 / the SAC paper (Table 1)."""

    gamma: float = 0.99
    """Discount factor γ of Eq. 11–12, in [0, 1]."""
    tau: float = 0.005
    """Polyak coefficient τ of the target critics (Alg. 1 line 22): 0 keeps them, 1 copies."""
    lr: float = 3e-4
    """Adam learning rate β of the actor, the critics and the temperature."""
    batch_size: int = 256
    """Mini-batch size of each gradient step (Alg. 1 line 13)."""
    buffer_size: int = 1_000_000
    """Replay-buffer capacity in transitions (preallocated; oldest overwritten first)."""
    hidden_sizes: tuple[int, ...] = (256, 256)
    """Hidden layer widths, shared by the actor and each of the two critics (ReLU)."""
    learning_starts: int = 100
    """Env steps of uniform-random actions before the first gradient step."""
    train_freq: int = 1
    """Env steps between two rounds of gradient steps."""
    gradient_steps: int = 1
    """Gradient steps per round (so the update-to-data ratio is gradient_steps / train_freq)."""
    alpha: float | str = "auto"
    """Temperature α: ``"auto"`` tunes log α toward `target_entropy`; a float fixes it."""
    initial_alpha: float = 1.0
    """Starting value of α when `alpha` is ``"auto"`` (SB3's ``"auto"`` starts at 1)."""
    target_entropy: float | None = None
    """Target entropy of the env-space action density; ``None`` means −|A| (action dim)."""
    actor_warmup: int = 0
    """Gradient steps in which only the critics learn (the actor and α stay put): an actor
    initialised by behaviour cloning is otherwise dragged away by a still-random critic."""
    bc_weight: float = 0.0
    """λ of a behaviour-cloning term λ·E‖ã(s_E) − a_E‖² on expert pairs (`SAC.set_bc_data`)
    added to the actor loss; ã is the deterministic (tanh-mean) action. 0 turns it off."""
    seed: int = 0
    """Seed of network initialisation, exploration noise, mini-batch indices and env resets."""
    device: str = "cpu"
    """Torch device of the gradient updates (``"cpu"``; seeded determinism is checked on CPU)."""
    torch_threads: int = 1
    """``torch.set_num_threads`` value applied when the agent is built (process-wide)."""
    flush_denormal: bool = True
    """Flush denormal floats to zero while `SAC.learn` runs (``torch.set_flush_denormal``, the
    thread's x86 FTZ/DAZ flags; switched off again when it returns, so code outside ``learn``
    computes as before). Adam's first moments of weights whose gradient is zero (dead ReLU
    units) decay through the denormal range, where float arithmetic is much slower (timings in
    docs/architecture.md). False leaves the flags alone (e.g. if you set them yourself)."""

    def __post_init__(self) -> None:
        def bad(name: str, why: str) -> InvalidInputError:
            return InvalidInputError(f"SACConfig.{name}: {why}, got {getattr(self, name)!r}")

        if not (0.0 <= self.gamma <= 1.0):
            raise bad("gamma", "must lie in [0, 1]")
        if not (0.0 <= self.tau <= 1.0):
            raise bad("tau", "must lie in [0, 1]")
        if not (math.isfinite(self.lr) and self.lr > 0):
            raise bad("lr", "must be a positive finite number")
        for name in ("batch_size", "buffer_size", "train_freq", "torch_threads"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise bad(name, "must be a positive integer")
        if not (math.isfinite(self.bc_weight) and self.bc_weight >= 0):
            raise bad("bc_weight", "must be a finite number >= 0")
        for name in ("learning_starts", "gradient_steps", "seed", "actor_warmup"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise bad(name, "must be a non-negative integer")
        hidden = self.hidden_sizes
        if not isinstance(hidden, tuple) or len(hidden) == 0:
            raise bad("hidden_sizes", "must be a non-empty tuple of positive integers")
        if any(isinstance(h, bool) or not isinstance(h, int) or h < 1 for h in hidden):
            raise bad("hidden_sizes", "must be a non-empty tuple of positive integers")
        if isinstance(self.alpha, str):
            if self.alpha != "auto":
                raise bad("alpha", 'must be "auto" or a non-negative float')
        elif not (math.isfinite(self.alpha) and self.alpha >= 0):
            raise bad("alpha", 'must be "auto" or a non-negative float')
        if not (math.isfinite(self.initial_alpha) and self.initial_alpha > 0):
            raise bad("initial_alpha", "must be a positive finite number")
        if self.target_entropy is not None and not math.isfinite(self.target_entropy):
            raise bad("target_entropy", "must be None or a finite float")
        if not isinstance(self.device, str) or not self.device:
            raise bad("device", "must be a torch device string such as 'cpu'")

    @property
    def auto_alpha(self) -> bool:
        """Whether the temperature is tuned (``alpha == "auto"``)."""
        return isinstance(self.alpha, str)
