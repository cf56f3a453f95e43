"""The GAIL/AIRL discriminator (`irl.adversarial`): its configuration, the networks, the
absorbing states' logits and the loss.

GAIL's ``logit = D_ψ(s, a)``; AIRL's ``f = g(s, a) + γ (1 − done) h(s') − h(s)`` and
``logit = f − log π(a|s)`` (``f`` alone without the policy term). The absorbing states' logits
are not trained by SGD: `absorbing_logits` gives the optimum of free logits under DAC's loss.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
import torch
from torch import nn

from irltp_lite.errors import DivergenceError, InvalidInputError

KINDS = ("gail", "airl")
ABSORBING = ("other", "goal")
"""The absorbing states, in `Discriminator.absorbing`'s order: after a terminal step away from
the goal (every terminal step without a goal sensor) and after one at the goal."""


def float_tensor(x) -> torch.Tensor:
    """``x`` as a float32 tensor (what enters the discriminator and the generators' networks)."""
    return torch.as_tensor(np.asarray(x, dtype=np.float32))


def mlp(sizes: tuple[int, ...]) -> nn.Sequential:
    """ReLU MLP with a linear output: ``sizes = (in, hidden..., out)``."""
    layers: list[nn.Module] = []
    for i, (n_in, n_out) in enumerate(pairwise(sizes)):
        layers.append(nn.Linear(n_in, n_out))
        if i < len(sizes) - 2:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


@dataclass(frozen=True)
class AdversarialConfig:
    """Hyper-parameters of the discriminator and of the alternation with SAC."""

    kind: str = "gail"
    """``"gail"`` or ``"airl"``."""
    hidden_sizes: tuple[int, ...] = (64, 64)
    """Hidden widths of the discriminator MLP(s)."""
    lr: float = 3e-4
    """Adam learning rate of the discriminator."""
    batch_size: int = 128
    """Expert pairs and agent pairs per discriminator step (each)."""
    round_steps: int = 250
    """SAC env steps between two discriminator rounds."""
    disc_steps: int = 25
    """Discriminator gradient steps per round (one per 10 env steps, as the Pendulum reference
    bench; at one per 50, on the 6×6×4 test setting, D told expert from agent pairs at 0.52
    against 0.51 after 8,000 env steps, at one per 10 at 0.66 against 0.32)."""
    recent: int = 5000
    """Agent pairs are drawn from the most recent ``recent`` transitions of the replay buffer."""
    gamma: float = 0.99
    """γ of AIRL's shaping term and of the absorbing state's value (SAC's discount)."""
    weight_decay: float = 1e-4
    """Adam L2 weight decay of the discriminator."""
    grad_penalty: float = 0.0
    """Weight of the gradient penalty ``(‖∇ logit‖ − 1)²`` on interpolated pairs (0: none;
    DAC uses 10, as the baselines and the reference benchmark do)."""
    absorbing: bool = True
    """Treat terminal steps with absorbing states (see the module docstring)."""
    airl_reward: str = "logit"
    """AIRL's reward for SAC: ``"logit"`` (``f − log π(a|s)``, the on-policy form) or ``"f"``
    (SAC adds the entropy term itself and the log π of stale replay actions is never used; the
    GAIL/AIRL baselines and the reference bench use it)."""
    policy_term: bool = True
    """AIRL: the discriminator's logit is ``f − log π(a|s)`` (Fu et al.); False: ``f`` alone,
    ``D = σ(f)`` (see `irl.adversarial` on what log π of replayed actions does off-policy)."""
    state_only: bool = False
    """AIRL: the reward ``g(s)`` ignores the action (the disentangled form of AIRL's §5)."""
    seed: int = 0
    """Seed of the discriminator's initialisation and batches."""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InvalidInputError(
                f"AdversarialConfig.kind must be one of {KINDS}, got {self.kind!r}"
            )
        if self.airl_reward not in ("f", "logit"):
            raise InvalidInputError(
                f"AdversarialConfig.airl_reward must be 'f' or 'logit', got {self.airl_reward!r}"
            )
        for name in ("batch_size", "round_steps", "disc_steps", "recent"):
            if getattr(self, name) < 1:
                raise InvalidInputError(f"AdversarialConfig.{name} must be >= 1")
        if not 0.0 <= self.gamma < 1.0 or self.grad_penalty < 0:
            raise InvalidInputError(
                f"AdversarialConfig: gamma must be in [0, 1) and grad_penalty >= 0, got "
                f"{self.gamma}, {self.grad_penalty}"
            )


class Discriminator(nn.Module):
    """GAIL's ``logit(s, a)``, or AIRL's ``g`` and ``h(s)`` with ``f = g + γ h(s') − h(s)``.

    Args:
        obs_dim, act_dim: sizes D and A.
        config: `AdversarialConfig` (kind, widths, γ, state_only).
    """

    def __init__(self, obs_dim: int, act_dim: int, config: AdversarialConfig):
        super().__init__()
        self.kind, self.gamma = config.kind, float(config.gamma)
        self.state_only = bool(config.state_only and self.kind == "airl")
        self.policy_term = bool(config.policy_term and self.kind == "airl")
        hidden = tuple(config.hidden_sizes)
        g_in = obs_dim if self.state_only else obs_dim + act_dim
        self.g = mlp((g_in, *hidden, 1))  # GAIL: the logit; AIRL: the reward g(s[, a])
        self.h = mlp((obs_dim, *hidden, 1)) if self.kind == "airl" else None  # shaping h(s)
        self.register_buffer("absorbing", torch.zeros(len(ABSORBING)))  # their logits

    def f(
        self,
        obs: torch.Tensor,
        action: torch.Tensor,
        next_obs: torch.Tensor,
        terminated: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """``(B,)``: GAIL's logit, or AIRL's ``f = g + γ (1 − done) h(s') − h(s)``."""
        g = self.g(obs if self.state_only else torch.cat([obs, action], 1)).squeeze(1)
        if self.h is None:
            return g
        h_next = self.h(next_obs).squeeze(1)
        if terminated is not None:
            h_next = h_next * (1.0 - terminated)
        return g + self.gamma * h_next - self.h(obs).squeeze(1)

    def logit(
        self,
        obs: torch.Tensor,
        action: torch.Tensor,
        next_obs: torch.Tensor,
        log_pi: torch.Tensor | None = None,
        terminated: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """``(B,)`` log D − log(1 − D): ``f`` (GAIL, AIRL without the policy term) or
        ``f − log π(a|s)`` (AIRL)."""
        f = self.f(obs, action, next_obs, terminated)
        if not self.policy_term:
            return f
        if log_pi is None:
            raise InvalidInputError("AIRL's discriminator needs log π(a|s)")
        return f - log_pi


@dataclass
class PairBatch:
    """Pairs that enter the discriminator: ``(B, D)``, ``(B, A)`` in [−1, 1], ``(B, D)``, ``(B,)``
    terminal flags, and AIRL's ``log π(a|s)`` ``(B,)`` (None for GAIL and for AIRL without the
    policy term)."""

    obs: torch.Tensor
    action: torch.Tensor
    next_obs: torch.Tensor
    terminated: torch.Tensor
    log_pi: torch.Tensor | None = None


def absorbing_logits(expert: tuple[np.ndarray, int], agent: tuple[np.ndarray, int]) -> np.ndarray:
    """The cross-entropy optimum of free absorbing-state logits, ``log(w_e / w_a)`` each.

    Each side is ``(terminal pairs into each absorbing state (K,), pairs)``; a side that adds
    one absorbing sample per terminal pair holds a share ``w_k = n_k / (N + Σ n)`` of samples
    of state k, smoothed by ½ a count (``(n_k + ½) / (N + Σ n + 1)``) so that a state one side
    never reaches keeps its logit finite.
    """

    def shares(side: tuple[np.ndarray, int]) -> np.ndarray:
        n, size = np.asarray(side[0], dtype=np.float64), float(side[1])
        return (n + 0.5) / (size + n.sum() + 1.0)

    return np.log(shares(expert) / shares(agent))


def absorbing_states(
    goal_sensor: Callable[[np.ndarray], np.ndarray] | None, next_obs: np.ndarray
) -> np.ndarray:
    """``(N,)`` index into `ABSORBING` of the state a terminal step into ``next_obs`` enters
    (``goal_sensor`` None: one absorbing state, index 0)."""
    if goal_sensor is None:
        return np.zeros(len(next_obs), dtype=np.int64)
    return np.asarray(goal_sensor(next_obs), dtype=np.int64)


def absorbed_counts(
    goal_sensor: Callable[[np.ndarray], np.ndarray] | None,
    next_obs: np.ndarray,
    terminated: np.ndarray,
) -> np.ndarray:
    """``(K,)`` terminal pairs into each absorbing state (`absorbing_logits`' counts)."""
    ends = np.asarray(terminated) > 0.5
    state = absorbing_states(goal_sensor, np.asarray(next_obs)[ends])
    return np.bincount(state, minlength=len(ABSORBING)).astype(np.float64)


def imitation_reward(
    disc: Discriminator,
    config: AdversarialConfig,
    pairs: PairBatch,
    absorbing_state: torch.Tensor | None = None,
) -> torch.Tensor:
    """``(B,)`` the generator's reward of ``pairs``: GAIL ``softplus(logit) = −log(1 − D)``;
    AIRL ``f`` (``airl_reward="f"``) or ``logit = log D − log(1 − D)``; a terminal pair also
    earns its absorbing state's discounted value, ``γ/(1 − γ)`` × that reward of the state's
    logit (``absorbing_state`` (B,) indices into `ABSORBING`; None: no tail)."""
    gail = config.kind == "gail"
    if config.kind == "airl" and config.airl_reward == "f":
        r = disc.f(pairs.obs, pairs.action, pairs.next_obs, pairs.terminated)
    else:
        r = disc.logit(pairs.obs, pairs.action, pairs.next_obs, pairs.log_pi, pairs.terminated)
    if gail:
        r = nn.functional.softplus(r)
    if config.absorbing and absorbing_state is not None:
        tail = disc.absorbing[absorbing_state]
        tail = nn.functional.softplus(tail) if gail else tail
        r = r + pairs.terminated * config.gamma / (1.0 - config.gamma) * tail
    return r


def gradient_penalty(
    disc: Discriminator,
    expert: PairBatch,
    agent: PairBatch,
    generator: torch.Generator | None = None,
) -> torch.Tensor:
    """``E (‖∇_x f(x̂)‖ − 1)²`` at random interpolates ``x̂`` of expert and agent pairs."""
    w = torch.rand(len(expert.obs), 1, generator=generator)
    parts = [
        (w * e + (1 - w) * a).requires_grad_(True)
        for e, a in zip(
            (expert.obs, expert.action, expert.next_obs),
            (agent.obs, agent.action, agent.next_obs),
            strict=True,
        )
    ]
    f = disc.f(*parts)
    grads = torch.autograd.grad(f.sum(), parts, create_graph=True, allow_unused=True)
    norm = torch.cat([g for g in grads if g is not None], 1).norm(dim=1)
    return (norm - 1.0).square().mean()


def discriminator_loss(
    disc: Discriminator,
    expert: PairBatch,
    agent: PairBatch,
    *,
    grad_penalty: float = 0.0,
    generator: torch.Generator | None = None,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Expert = 1, agent = 0 cross-entropy (+ gradient penalty, interpolation weights drawn
    from ``generator``); also both sides' logits. The absorbing state's logit is not trained
    here: `absorbing_logits` gives their optimum."""
    bce = nn.functional.binary_cross_entropy_with_logits
    le, la = (
        disc.logit(b.obs, b.action, b.next_obs, b.log_pi, b.terminated) for b in (expert, agent)
    )
    loss = bce(le, torch.ones_like(le)) + bce(la, torch.zeros_like(la))
    if grad_penalty > 0 and len(expert.obs) == len(agent.obs):
        loss = loss + grad_penalty * gradient_penalty(disc, expert, agent, generator)
    return loss, le, la


class DiscriminatorRounds:
    """What GAIL and AIRL share whatever their generator: the `Discriminator`, its Adam, the
    expert pairs as tensors, the goal sensor, batch RNGs and the per-round history; a learner
    subclasses it (`irl.adversarial`, `irl.adversarial_ppo`).

    Args:
        obs_dim, act_dim: the generator's observation and action sizes (the expert's must match).
        expert: expert `Transitions`, actions in [−1, 1].
        config: `AdversarialConfig`.
        goal_sensor: ``(N, D)`` observations → ``(N,)`` bool "at the goal", which tells the two
            absorbing states apart (`ABSORBING`); None: one absorbing state.
    """

    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        expert,
        config: AdversarialConfig,
        goal_sensor: Callable[[np.ndarray], np.ndarray] | None = None,
    ):
        if expert.obs.shape[1] != obs_dim or expert.actions.shape[1] != act_dim:
            raise InvalidInputError(
                f"expert pairs have {expert.obs.shape[1]} observation and "
                f"{expert.actions.shape[1]} action values, the env {obs_dim} and {act_dim}"
            )
        self.config = config
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(config.seed)
            self.disc = Discriminator(obs_dim, act_dim, config)
        self.optimizer = torch.optim.Adam(
            self.disc.parameters(), config.lr, weight_decay=config.weight_decay
        )
        self.expert = [
            float_tensor(x)
            for x in (expert.obs, expert.actions, expert.next_obs, expert.terminated)
        ]
        self.goal_sensor = goal_sensor
        self._expert_ends: tuple[np.ndarray, int] | None = None  # first read after a reset
        self.rng = np.random.default_rng([config.seed, 7])
        self._gen = torch.Generator().manual_seed(config.seed)
        self.history: dict[str, list[float]] = {"loss": [], "expert_d": [], "agent_d": []}

    def step(self, expert: PairBatch, agent: PairBatch) -> tuple[float, torch.Tensor, torch.Tensor]:
        """One Adam step of `discriminator_loss` (the config's gradient penalty): the loss and
        both sides' logits, detached; DivergenceError on a non-finite loss."""
        loss, le, la = discriminator_loss(
            self.disc, expert, agent, grad_penalty=self.config.grad_penalty, generator=self._gen
        )
        if not torch.isfinite(loss):
            raise DivergenceError("discriminator loss is not finite")
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.optimizer.step()
        return float(loss.detach()), le.detach(), la.detach()

    def end_round(
        self, losses: list[float], le: torch.Tensor, la: torch.Tensor, agent_ends: tuple
    ) -> float:
        """Set the absorbing logits at their optimum against the expert set's terminal counts
        (``agent_ends``: the agent side's counts and pairs, `absorbing_logits`) and log the
        round's mean loss and last D on either side; the mean loss."""
        if self._expert_ends is None:  # the goal sensor reads the env after its first reset
            nxt, done = (x.numpy() for x in (self.expert[2], self.expert[3]))
            self._expert_ends = (absorbed_counts(self.goal_sensor, nxt, done), len(done))
        logits = absorbing_logits(self._expert_ends, agent_ends)
        self.disc.absorbing.copy_(torch.as_tensor(logits, dtype=torch.float32))
        self.history["loss"].append(float(np.mean(losses)))
        self.history["expert_d"].append(float(torch.sigmoid(le).mean()))
        self.history["agent_d"].append(float(torch.sigmoid(la).mean()))
        return self.history["loss"][-1]
