"""Adversarial imitation: GAIL (Ho & Ermon 2016) and AIRL (Fu, Luo & Levine 2018), with our SAC
as the generator (off-policy, as DAC, Kostrikov et al. 2019), the GAIL/AIRL rows of the IRL-TP
paper's Tables 1–2. Works on any gymnasium env with a 1-D Box observation and a Box action.

A discriminator D(s, a) = σ(logit) is trained to tell expert pairs (label 1) from the agent's
(label 0); SAC maximises a reward computed from D on each sampled mini-batch (`SAC` ``reward_fn``,
Alg. 1 line 12). Actions enter D normalised to [−1, 1]^A (the `Transitions` convention), whatever
the env's Box bounds:

* GAIL: ``logit = D_ψ(s, a)`` (an MLP), reward ``−log(1 − D) = softplus(logit)``;
* AIRL: ``f(s, a, s') = g(s, a) + γ (1 − done) h(s') − h(s)`` (reward and shaping MLPs; ``g(s)``
  with ``state_only``), the discriminator ``D = exp f / (exp f + π(a|s))``, i.e.
  ``logit = f − log π(a|s)``, and the reward ``log D − log(1 − D) = f − log π(a|s)``, whose
  ``− log π`` is an entropy bonus: SAC adds its own, so SAC may be given ``f`` alone
  (``airl_reward="f"``, as the baselines do; with ``f − log π`` evaluated on old replay actions
  under the current policy, AIRL on Pendulum fell from ≥ 83 % of the expert's return to below
  the random policy's once the policy sharpened). ``g`` is the transferable reward estimate;
  ``h`` of the terminal state is 0 (the episode ends there).

Terminal steps (DAC's absorbing state): after a terminated step the episode sits in an absorbing
state forever. GAIL and AIRL give that state a logit of its own (`Discriminator.absorbing`): DAC
trains a free logit on one absorbing sample per terminal pair on either side, whose
cross-entropy optimum depends on the two sides' terminal shares alone, so it is set to that
optimum after every round (`absorbing_logits`; an SGD-trained scalar moves at most ``lr`` a step
and stayed near 0, which left GAIL's crashes paid as if the agent were the expert). With a
``goal_sensor`` (the agent's own reading of its observation, as IRL-TP's r_θ has it) there are
two absorbing states, after a terminal step at the goal and after any other (`ABSORBING`); the
expert's flights end at the goal, so crashing earns the logit of a state the expert never
reaches. The terminal step's reward gains its absorbing state's discounted value,
``γ/(1 − γ) · softplus(logit)`` (GAIL) or ``γ/(1 − γ) · logit`` (AIRL, whose reward is a
logit), so a positive per-step reward no longer pays the agent for surviving and a negative one
no longer pays it for crashing (the survival bias DAC describes, and its mirror image: without
the term, AIRL's generator at full scale ended every training episode by crashing, 20 steps in;
docs/reference-tasks.md).
The discriminator is regularised by an L2 weight decay and, optionally, a gradient penalty on
interpolated pairs (WGAN-GP, as DAC; ``grad_penalty``, 10 in the GAIL/AIRL baselines).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
import torch
from torch import nn

from irltp_lite.demos.transitions import Transitions
from irltp_lite.errors import DivergenceError, InvalidInputError
from irltp_lite.rl import SAC
from irltp_lite.rl.networks import squashed_gaussian_log_prob

KINDS = ("gail", "airl")
ABSORBING = ("other", "goal")
"""The absorbing states, in `Discriminator.absorbing`'s order: after a terminal step away from
the goal (every terminal step without a goal sensor) and after one at the goal."""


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
        """``(B,)`` log D − log(1 − D): ``f`` (GAIL) or ``f − log π(a|s)`` (AIRL)."""
        f = self.f(obs, action, next_obs, terminated)
        if self.h is None:
            return f
        if log_pi is None:
            raise InvalidInputError("AIRL's discriminator needs log π(a|s)")
        return f - log_pi


@dataclass
class PairBatch:
    """Pairs that enter the discriminator: ``(B, D)``, ``(B, A)`` in [−1, 1], ``(B, D)``, ``(B,)``
    terminal flags, and AIRL's ``log π(a|s)`` ``(B,)`` (None for GAIL)."""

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


def policy_log_prob(actor, obs: torch.Tensor, action: torch.Tensor, clip: float = 1e-5):
    """``log π(a|s)`` ``(B,)`` of given actions in (−1, 1)^A under SAC's squashed Gaussian.

    Given (not sampled) actions have no stored pre-tanh value, so ``u = atanh(clip(a))``; the
    clip keeps saturated actions finite (only for given actions, never our samples).
    """
    u = torch.atanh(action.clamp(-1.0 + clip, 1.0 - clip))
    mu, log_std = actor(obs)
    return squashed_gaussian_log_prob(u, (u - mu) / log_std.exp(), log_std, 0.0)


def _tensor(x) -> torch.Tensor:
    return torch.as_tensor(np.asarray(x, dtype=np.float32))


class AdversarialImitation:
    """GAIL or AIRL: a `Discriminator` trained against a SAC generator.

    Args:
        env: the training env (its own reward is only logged, never learnt from).
        expert: expert `Transitions` in the env's observation space, actions in [−1, 1].
        config: `AdversarialConfig`.
        sac_config: the generator's `SACConfig`.
        goal_sensor: ``(N, D)`` observations → ``(N,)`` bool "at the goal" (e.g.
            `irl.reward_net.GoalSensor`), which tells the two absorbing states apart (`ABSORBING`);
            None: one absorbing state.
    """

    def __init__(
        self,
        env,
        expert: Transitions,
        config: AdversarialConfig,
        sac_config,
        goal_sensor: Callable[[np.ndarray], np.ndarray] | None = None,
    ):

        if len(expert) == 0:
            raise InvalidInputError("AdversarialImitation: no expert transitions")
        self.config = config
        self.agent = SAC(env, sac_config, reward_fn=self.reward)
        o, a = self.agent.obs_dim, self.agent.act_dim
        if expert.obs.shape[1] != o or expert.actions.shape[1] != a:
            raise InvalidInputError(
                f"expert pairs have {expert.obs.shape[1]} observation and "
                f"{expert.actions.shape[1]} action values, the env {o} and {a}"
            )
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(config.seed)
            self.disc = Discriminator(o, a, config)
        self.optimizer = torch.optim.Adam(
            self.disc.parameters(), config.lr, weight_decay=config.weight_decay
        )
        self.expert = [
            _tensor(x) for x in (expert.obs, expert.actions, expert.next_obs, expert.terminated)
        ]
        self.goal_sensor = goal_sensor
        self._expert_ends: tuple[np.ndarray, int] | None = None  # first read after a reset
        self.rng = np.random.default_rng([config.seed, 7])
        self._gen = torch.Generator().manual_seed(config.seed)
        self.history: dict[str, list[float]] = {"loss": [], "expert_d": [], "agent_d": []}

    # --- the reward SAC sees (evaluated on each mini-batch) -----------------------------------
    def _normalised(self, action) -> torch.Tensor:
        """Env-space actions → [−1, 1] (D sees expert and agent actions on one scale)."""
        a = np.asarray(action, dtype=np.float32)
        return _tensor((a - self.agent.action_center) / self.agent.action_scale)

    @torch.no_grad()
    def reward(
        self,
        obs: np.ndarray,
        action: np.ndarray,
        next_obs: np.ndarray,
        terminated: np.ndarray | None = None,
    ) -> np.ndarray:
        """``(B,)`` GAIL ``−log(1 − D) = softplus(logit)``; AIRL ``f`` or ``log D − log(1 − D)``.

        ``action`` is in env units and ``terminated`` holds the pairs' terminal flags (SAC's
        ``reward_fn`` contract); without it every pair counts as non-terminal.
        """
        cfg = self.config
        done = None if terminated is None else _tensor(terminated)
        s, a, s2 = _tensor(obs), self._normalised(action), _tensor(next_obs)
        if cfg.kind == "airl":
            r = (
                self.disc.f(s, a, s2, done)
                if cfg.airl_reward == "f"
                else self._logit(s, a, s2, done)
            )
            r_absorbing = self.disc.absorbing
        else:
            r = nn.functional.softplus(self._logit(s, a, s2, done))
            r_absorbing = nn.functional.softplus(self.disc.absorbing)
        if cfg.absorbing and done is not None:  # + the absorbing tail's value
            state = _tensor(self._absorbing_state(next_obs)).long()
            r = r + done * cfg.gamma / (1.0 - cfg.gamma) * r_absorbing[state]
        return r.numpy()

    def _absorbing_state(self, next_obs: np.ndarray) -> np.ndarray:
        """``(N,)`` index into `ABSORBING` of the state a terminal step into ``next_obs`` enters."""
        if self.goal_sensor is None:
            return np.zeros(len(next_obs), dtype=np.int64)
        return np.asarray(self.goal_sensor(next_obs), dtype=np.int64)

    def _absorbed(self, next_obs: np.ndarray, terminated: np.ndarray) -> np.ndarray:
        """``(K,)`` terminal pairs into each absorbing state."""
        ends = np.asarray(terminated) > 0.5
        state = self._absorbing_state(np.asarray(next_obs)[ends])
        return np.bincount(state, minlength=len(ABSORBING)).astype(np.float64)

    def _log_pi(self, s: torch.Tensor, a: torch.Tensor) -> torch.Tensor | None:
        if self.config.kind != "airl":
            return None
        with torch.no_grad():
            return policy_log_prob(self.agent.actor, s, a)

    def _logit(self, s, a, s2, done=None) -> torch.Tensor:
        return self.disc.logit(s, a, s2, self._log_pi(s, a), done)

    @torch.no_grad()
    def probability(self, obs: np.ndarray, action: np.ndarray, next_obs: np.ndarray) -> np.ndarray:
        """``(B,)`` D(s, a[, s']) of pairs with actions in [−1, 1]: P(the pair is the expert's)."""
        s, a, s2 = _tensor(obs), _tensor(action), _tensor(next_obs)
        return torch.sigmoid(self._logit(s, a, s2)).numpy()

    # --- training -------------------------------------------------------------------------------
    def _batch(self, obs, action, next_obs, terminated) -> PairBatch:
        s, a = _tensor(obs), _tensor(action)
        return PairBatch(s, a, _tensor(next_obs), _tensor(terminated), self._log_pi(s, a))

    def update_discriminator(self) -> float:
        """``disc_steps`` steps of binary cross-entropy, expert = 1 and agent = 0, then the
        absorbing states' logits at their optimum (`absorbing_logits`, from the expert set's and
        the sampled agent pairs' terminal shares); mean loss."""
        cfg, losses, agent_ends = self.config, [], np.zeros(len(ABSORBING))
        # the agent's own newest transitions: never expert pairs prefilled into its buffer
        recent = min(cfg.recent, max(1, self.agent.num_timesteps))
        for _ in range(cfg.disc_steps):
            idx = torch.as_tensor(self.rng.integers(len(self.expert[0]), size=cfg.batch_size))
            expert = self._batch(*(x[idx] for x in self.expert))
            obs, act, nxt, _, done = self.agent.buffer.sample_recent(
                cfg.batch_size, self.rng, recent
            )
            agent_ends += self._absorbed(nxt, done)
            agent = self._batch(obs, act, nxt, done)  # stored actions are already in [−1, 1]
            loss, le, la = discriminator_loss(
                self.disc, expert, agent, grad_penalty=cfg.grad_penalty, generator=self._gen
            )
            if not torch.isfinite(loss):
                raise DivergenceError("discriminator loss is not finite")
            self.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            self.optimizer.step()
            losses.append(float(loss.detach()))
        if self._expert_ends is None:
            nxt, done = (x.numpy() for x in (self.expert[2], self.expert[3]))
            self._expert_ends = (self._absorbed(nxt, done), len(done))
        logits = absorbing_logits(self._expert_ends, (agent_ends, cfg.disc_steps * cfg.batch_size))
        self.disc.absorbing.copy_(torch.as_tensor(logits, dtype=torch.float32))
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
