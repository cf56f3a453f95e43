"""Adversarial imitation: GAIL (Ho & Ermon 2016) and AIRL (Fu, Luo & Levine 2018), with our SAC
as the generator (off-policy, as DAC, Kostrikov et al. 2019), the GAIL/AIRL rows of the IRL-TP
paper's Tables 1–2.

A discriminator D(s, a) = σ(logit) is trained to tell expert pairs (label 1) from the agent's
(label 0); SAC maximises a reward computed from D on each sampled mini-batch (`SAC` ``reward_fn``,
Alg. 1 line 12):

* GAIL: ``logit = D_ψ(s, a)`` (an MLP), reward ``−log(1 − D) = softplus(logit)``;
* AIRL: ``f(s, a, s') = g(s, a) + γ h(s') − h(s)`` (reward and shaping MLPs), the discriminator
  ``D = exp f / (exp f + π(a|s))``, i.e. ``logit = f − log π(a|s)``, and the reward
  ``log D − log(1 − D) = f − log π(a|s)``. ``g`` is the transferable reward estimate.

Departures: no absorbing-state treatment (the reward function sees ``(s, a, s')`` only, so
``h(s')`` is not masked at terminal steps); GAIL's positive reward therefore carries the
survival bias DAC describes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
import torch
from torch import nn

from irltp_lite.errors import DivergenceError, InvalidInputError
from irltp_lite.rl.networks import squashed_gaussian_log_prob
from irltp_lite.transitions import Transitions

KINDS = ("gail", "airl")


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
    round_steps: int = 500
    """SAC env steps between two discriminator rounds."""
    disc_steps: int = 10
    """Discriminator gradient steps per round."""
    recent: int = 5000
    """Agent pairs are drawn from the most recent ``recent`` transitions of the replay buffer."""
    gamma: float = 0.99
    """γ of AIRL's shaping term (SAC's discount)."""
    weight_decay: float = 1e-4
    """Adam L2 weight decay of the discriminator."""
    seed: int = 0
    """Seed of the discriminator's initialisation and batches."""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InvalidInputError(
                f"AdversarialConfig.kind must be one of {KINDS}, got {self.kind!r}"
            )
        for name in ("batch_size", "round_steps", "disc_steps", "recent"):
            if getattr(self, name) < 1:
                raise InvalidInputError(f"AdversarialConfig.{name} must be >= 1")


class Discriminator(nn.Module):
    """GAIL's ``logit(s, a)``, or AIRL's ``g(s, a)`` and ``h(s)`` with ``f = g + γ h(s') − h(s)``.

    Args:
        obs_dim, act_dim: sizes D and A.
        config: `AdversarialConfig` (kind, widths, γ).
    """

    def __init__(self, obs_dim: int, act_dim: int, config: AdversarialConfig):
        super().__init__()
        self.kind, self.gamma = config.kind, float(config.gamma)
        hidden = tuple(config.hidden_sizes)
        self.g = mlp((obs_dim + act_dim, *hidden, 1))  # GAIL: the logit; AIRL: the reward g(s, a)
        self.h = mlp((obs_dim, *hidden, 1)) if self.kind == "airl" else None  # shaping h(s)

    def f(self, obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
        """``(B,)``: GAIL's logit, or AIRL's shaped ``f = g(s, a) + γ h(s') − h(s)``."""
        g = self.g(torch.cat([obs, action], 1)).squeeze(1)
        if self.h is None:
            return g
        return g + self.gamma * self.h(next_obs).squeeze(1) - self.h(obs).squeeze(1)

    def logit(self, obs, action, next_obs, log_pi: torch.Tensor | None = None) -> torch.Tensor:
        """``(B,)`` log D − log(1 − D): ``f`` (GAIL) or ``f − log π(a|s)`` (AIRL)."""
        f = self.f(obs, action, next_obs)
        if self.h is None:
            return f
        if log_pi is None:
            raise InvalidInputError("AIRL's discriminator needs log π(a|s)")
        return f - log_pi


def policy_log_prob(actor, obs: torch.Tensor, action: torch.Tensor, clip: float = 1e-5):
    """``log π(a|s)`` ``(B,)`` of given actions in (−1, 1)^A under SAC's squashed Gaussian.

    Given (not sampled) actions have no stored pre-tanh value, so ``u = atanh(clip(a))``; the
    clip keeps saturated actions finite (PITFALLS: only for given actions, never our samples).
    """
    u = torch.atanh(action.clamp(-1.0 + clip, 1.0 - clip))
    mu, log_std = actor(obs)
    return squashed_gaussian_log_prob(u, (u - mu) / log_std.exp(), log_std, 0.0)


class AdversarialImitation:
    """GAIL or AIRL: a `Discriminator` trained against a SAC generator.

    Args:
        env: the training env (its own reward is only logged, never learnt from).
        expert: expert `Transitions` in the env's observation space.
        config: `AdversarialConfig`.
        sac_config: the generator's `SACConfig`.
    """

    def __init__(self, env, expert: Transitions, config: AdversarialConfig, sac_config):
        from irltp_lite.rl import SAC

        if len(expert) == 0:
            raise InvalidInputError("AdversarialImitation: no expert transitions")
        self.config = config
        self.agent = SAC(env, sac_config, reward_fn=self.reward)
        o, a = self.agent.obs_dim, self.agent.act_dim
        if expert.obs.shape[1] != o:
            raise InvalidInputError(
                f"expert observations have {expert.obs.shape[1]} values, the env {o}"
            )
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(config.seed)
            self.disc = Discriminator(o, a, config)
        self.optimizer = torch.optim.Adam(
            self.disc.parameters(), config.lr, weight_decay=config.weight_decay
        )
        self.expert = [torch.as_tensor(x) for x in (expert.obs, expert.actions, expert.next_obs)]
        self.rng = np.random.default_rng([config.seed, 7])
        self.history: dict[str, list[float]] = {"loss": [], "expert_d": [], "agent_d": []}

    # --- the reward SAC sees (evaluated on each mini-batch) -----------------------------------
    @torch.no_grad()
    def reward(
        self,
        obs: np.ndarray,
        action: np.ndarray,
        next_obs: np.ndarray,
        terminated: np.ndarray | None = None,
    ) -> np.ndarray:
        """``(B,)`` GAIL ``−log(1 − D) = softplus(logit)`` or AIRL ``log D − log(1 − D)``
        (``terminated``, SAC's ``reward_fn`` argument, does not change it)."""
        s, a, s2 = (
            torch.as_tensor(np.asarray(x, dtype=np.float32)) for x in (obs, action, next_obs)
        )
        logit = self._logit(s, a, s2)
        r = nn.functional.softplus(logit) if self.config.kind == "gail" else logit
        return r.numpy()

    def _logit(self, s, a, s2) -> torch.Tensor:
        log_pi = None
        if self.config.kind == "airl":
            with torch.no_grad():
                log_pi = policy_log_prob(self.agent.actor, s, a)
        return self.disc.logit(s, a, s2, log_pi)

    @torch.no_grad()
    def probability(self, obs: np.ndarray, action: np.ndarray, next_obs: np.ndarray) -> np.ndarray:
        """``(B,)`` D(s, a[, s']): the discriminator's probability that a pair is the expert's."""
        s, a, s2 = (
            torch.as_tensor(np.asarray(x, dtype=np.float32)) for x in (obs, action, next_obs)
        )
        return torch.sigmoid(self._logit(s, a, s2)).numpy()

    # --- training -------------------------------------------------------------------------------
    def _agent_batch(self, n: int) -> list[torch.Tensor]:
        buf = self.agent.buffer
        recent = min(self.config.recent, buf.size)
        rows = (buf.pos - 1 - self.rng.integers(recent, size=n)) % buf.capacity
        data = buf.data[rows]
        return [
            torch.as_tensor(data[:, sl])
            for sl in (buf.obs_slice, buf.act_slice, buf.next_obs_slice)
        ]

    def update_discriminator(self) -> float:
        """``disc_steps`` steps of binary cross-entropy, expert = 1 and agent = 0; mean loss."""
        cfg, losses = self.config, []
        bce = nn.functional.binary_cross_entropy_with_logits
        for _ in range(cfg.disc_steps):
            idx = torch.as_tensor(self.rng.integers(len(self.expert[0]), size=cfg.batch_size))
            expert = [x[idx] for x in self.expert]
            agent = self._agent_batch(cfg.batch_size)
            le, la = self._logit(*expert), self._logit(*agent)
            loss = bce(le, torch.ones_like(le)) + bce(la, torch.zeros_like(la))
            if not torch.isfinite(loss):
                raise DivergenceError("discriminator loss is not finite")
            self.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            self.optimizer.step()
            losses.append(float(loss.detach()))
        self.history["loss"].append(float(np.mean(losses)))
        self.history["expert_d"].append(float(torch.sigmoid(le.detach()).mean()))
        self.history["agent_d"].append(float(torch.sigmoid(la.detach()).mean()))
        return self.history["loss"][-1]

    def train(self, total_steps: int, *, progress: bool = False) -> AdversarialImitation:
        """Alternate ``round_steps`` SAC env steps and a discriminator round, ``total_steps`` in all."""
        from tqdm.auto import tqdm

        cfg = self.config
        rounds = max(1, math.ceil(total_steps / cfg.round_steps))
        bar = tqdm(total=total_steps, desc=cfg.kind.upper(), disable=not progress, mininterval=1.0)
        done = 0
        for _ in range(rounds):
            steps = min(cfg.round_steps, total_steps - done)
            if steps <= 0:
                break
            self.agent.learn(steps, progress=False)
            done += steps
            self.update_discriminator()
            bar.update(steps)
            bar.set_postfix(
                d_e=f"{self.history['expert_d'][-1]:.2f}",
                d_a=f"{self.history['agent_d'][-1]:.2f}",
                refresh=False,
            )
        bar.close()
        return self

    def predict(self, obs: np.ndarray) -> np.ndarray:
        """The generator's deterministic action."""
        return self.agent.predict(obs)
