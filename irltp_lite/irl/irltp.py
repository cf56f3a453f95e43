"""IRL-TP (paper §3.4, Algorithm 1): deep MaxEnt reward learning alternated with SAC.

Outer loop (IRL): K SAC steps under the current reward r_θ (Alg. 1 lines 7–24; rewards are
computed when mini-batches are sampled, line 12), the agent's trajectories of those K steps give
μ_π (Eq. 7, line 26), and the reward network takes a gradient step on the sample estimate of
the MaxEnt log-likelihood gradient E_E[∇r_θ] − E_π[∇r_θ] (Eq. 10; for a linear reward exactly
μ_E − μ_π, Eq. 13; line 28), until ‖μ_E − μ_π‖₂ ≤ ε (Eq. 14, line 29) or the budget ends.

Terminal states. Episodes end on success *and* on collision. With the usual "no bootstrap after
a terminal state", the sign of a learned reward decides the policy: negative everywhere teaches
the agent to crash early (ending the episode stops the losses), positive everywhere to loiter and
never reach the goal (we saw both). We use absorbing states (Kostrikov et al. 2019, "DAC"):
after a success the episode enters an absorbing *goal* state, after a collision an absorbing
*crash* state, and stays there forever; their discounted visits count in μ (weight γ^{T+1}
after a terminal step at t = T, indicator columns `reward_net.TERMINAL_NAMES`), and SAC sees
the terminal transition's reward plus the absorbing state's value ``γ r_abs / (1 − γ)``.
``terminal`` chooses their rewards:

* ``"bounds"`` (default): the per-step reward is ``B (0.98 tanh(f_θ / B) − 1)``, inside
  [−1.98B, −0.02B] even when tanh saturates in float32; the goal state gets 0, above that range,
  and the crash state −2B, below it. Then, for any
  learned f_θ, reaching the goal beats flying on, which beats crashing (a crash's value −2Bγ/(1−γ)
  is below that of any flight), so neither crashing early nor loitering can be optimal; what
  the reward learns is *how* to fly (the only task knowledge put in is "goal good, crash bad").
* ``"learned"``: both absorbing rewards are r_θ of their indicator rows, learned like any other
  (the expert raises r(goal), the agent's crashes lower r(crash)); in our runs this let the agent
  loiter in expert-like states, worth as much per step as the goal.
* ``"none"``: plain terminal transitions (the pitfall above, for comparison).

An output-magnitude penalty λ · mean f_θ² and Adam weight decay keep f_θ, the paper's
linear-output network (Eq. 5), small.

Checkpoints. `IRLTP.save_checkpoint` between outer iterations writes the whole state of
Algorithm 1 (SAC with its replay buffer and RNGs, r_θ and its Adam, history, model selection)
atomically (`irltp_lite.checkpoint`); `IRLTP.load_checkpoint` continues bit-identically to a run
never interrupted. The env's episode in progress is not cut: the `TrajectoryRecorder` keeps the
env RNG states at that episode's reset and its actions, and the load replays them.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import tempfile
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
import torch

from irltp_lite.errors import DivergenceError, InvalidInputError, SchemaVersionError
from irltp_lite.irl.reward_net import (
    ALL_GROUPS,
    TransitionFeatures,
    discount_weights,
    feature_expectation,
    make_reward_net,
)
from irltp_lite.rl import SAC, SACConfig
from irltp_lite.transitions import Transitions

if TYPE_CHECKING:
    from irltp_lite.training_log import ScalarLogger


@dataclass(frozen=True)
class IRLTPConfig:
    """Hyper-parameters of IRL-TP (Algorithm 1)."""

    outer_iterations: int = 200
    """Largest number of outer (IRL) iterations; training may stop earlier at ε."""
    steps_per_iteration: int = 1000
    """K: SAC env steps per outer iteration (Alg. 1 line 7)."""
    epsilon: float = 0.05
    """ε of Eq. 14 on the (1 − γ)-normalised, expert-standardised feature expectations."""
    reward_hidden: tuple[int, int] | None = (64, 64)
    """Widths of r_θ's two hidden ReLU layers (Eq. 4); ``None`` is the linear reward of Eq. 13."""
    reward_lr: float = 3e-3
    """Adam learning rate of the reward network (α of Eq. 13)."""
    reward_weight_decay: float = 1e-4
    """L2 weight decay of the reward's Adam."""
    output_penalty: float = 0.1
    """λ of the output-magnitude penalty λ · (mean f_θ(E)² + mean f_θ(π)² [+ Σ_abs f_θ²])."""
    reward_bound: float | None = 1.0
    """B of the bounded reward (module docstring); None: f_θ itself (not with "bounds")."""
    terminal: str = "bounds"
    """Absorbing-state rewards: ``"bounds"``, ``"learned"`` or ``"none"`` (module docstring)."""
    reward_steps: int = 20
    """Reward gradient steps per outer iteration (on the same expert and agent samples)."""
    feature_groups: tuple[str, ...] = ALL_GROUPS
    """Reward-feature groups kept (`reward_net.ALL_GROUPS`; the ablations drop some)."""
    alpha: float | str = "auto"
    """SAC temperature: ``"auto"`` (tuned to −|A|) or a fixed α ≥ 0."""
    initial_alpha: float = 0.05
    """Starting α when tuned."""
    target_entropy: float | None = None
    """Entropy target of the tuned α (None: SAC's −|A|)."""
    expert_init: bool = True
    """Expert-based initialisation: behaviour cloning of the actor and expert transitions in the
    replay buffer."""
    bc_epochs: int = 30
    """Behaviour-cloning epochs over the expert pairs (with ``expert_init``)."""
    bc_objective: str = "mse"
    """`SAC.pretrain_bc` objective: ``"mse"`` fits the deterministic action that is flown
    (30 epochs: 20/20 held-out dense 8×8×4 successes), ``"nll"`` the whole density (75 % after
    100 epochs on the same data)."""
    actor_warmup: int = 1000
    """SAC gradient steps that train only the critics (with ``expert_init``): a random critic
    would otherwise drag the cloned actor away (0/20 successes after 1,000 steps without)."""
    validation_scenarios: int = 30
    """Training scenarios on which the policy is validated after every outer iteration, keeping
    the best (`IRLTP.train`'s ``validate``); 0: keep the last policy."""
    patience: int | None = 5
    """With validation: stop after this many outer iterations without a validation score at
    least as good as the best (`IRLTP.stalled`); None: run the whole budget. Under a reward
    still being learnt the fine-tuning drifts from the cloned policy after some 10–20 outer
    iterations (10×10×5 dense), so running on only costs time."""
    bc_weight: float = 50.0
    """λ of the behaviour-cloning term kept in the actor loss (with ``expert_init``; 0: off).
    On 10×10×5 dense worlds (300 demonstrations, 20,000 steps, seed 0) λ = 50 kept 100/100
    held-out successes where λ = 5 had drifted to 32 %."""
    gamma: float = 0.95
    """Discount γ of SAC (Eq. 11–12), and of the feature expectations unless `feature_gamma`.
    0.95 rather than 0.99: the crash value −2Bγ/(1−γ) is −38 instead of −198, which kept the
    critic losses small and gave 17 % instead of 3 % held-out success on 6x6x4 (20k steps)."""
    feature_gamma: float | None = 0.99
    """Discount of the feature expectations (Eq. 6–7) when it differs from SAC's (None: γ)."""
    hidden_sizes: tuple[int, ...] = (128, 128)
    """SAC actor/critic hidden layers."""
    batch_size: int = 128
    """SAC mini-batch size."""
    lr: float = 3e-4
    """SAC learning rate β."""
    buffer_size: int = 200_000
    """Replay-buffer capacity."""
    learning_starts: int = 500
    """Random-action steps before SAC updates when there is no expert initialisation."""
    train_freq: int = 2
    """Env steps between SAC gradient rounds."""
    gradient_steps: int = 1
    """SAC gradient steps per round."""
    seed: int = 0
    """Seed of the SAC agent and of the reward network."""

    def __post_init__(self) -> None:
        if self.patience is not None and not (
            isinstance(self.patience, int) and self.patience >= 1
        ):
            raise InvalidInputError(
                f"IRLTPConfig.patience must be None or an integer >= 1, got {self.patience!r}"
            )
        for name in ("outer_iterations", "steps_per_iteration", "reward_steps", "batch_size"):
            if getattr(self, name) < 1:
                raise InvalidInputError(
                    f"IRLTPConfig.{name} must be >= 1, got {getattr(self, name)}"
                )
        if not (self.epsilon >= 0 and self.reward_lr > 0 and self.output_penalty >= 0):
            raise InvalidInputError("IRLTPConfig: epsilon, output_penalty >= 0 and reward_lr > 0")
        if self.feature_gamma is not None and not 0.0 < self.feature_gamma < 1.0:
            raise InvalidInputError(
                f"IRLTPConfig.feature_gamma must lie in (0, 1), got {self.feature_gamma}"
            )
        if self.terminal not in ("bounds", "learned", "none"):
            raise InvalidInputError(
                f"IRLTPConfig.terminal: bounds|learned|none, got {self.terminal!r}"
            )
        if self.terminal == "bounds" and not (self.reward_bound or 0) > 0:
            raise InvalidInputError('IRLTPConfig: terminal="bounds" needs a reward_bound > 0')
        if not set(self.feature_groups) <= set(ALL_GROUPS) or not self.feature_groups:
            raise InvalidInputError(
                f"IRLTPConfig.feature_groups must be a non-empty subset of {ALL_GROUPS}, "
                f"got {self.feature_groups}"
            )

    def sac_config(self) -> SACConfig:
        """The inner SAC's configuration."""
        return SACConfig(
            gamma=self.gamma,
            lr=self.lr,
            batch_size=self.batch_size,
            buffer_size=self.buffer_size,
            hidden_sizes=tuple(self.hidden_sizes),
            learning_starts=0 if self.expert_init else self.learning_starts,
            train_freq=self.train_freq,
            gradient_steps=self.gradient_steps,
            alpha=self.alpha,
            initial_alpha=self.initial_alpha,
            target_entropy=self.target_entropy,
            actor_warmup=self.actor_warmup if self.expert_init else 0,
            bc_weight=self.bc_weight if self.expert_init else 0.0,
            seed=self.seed,
        )


def _env_layers(env: gym.Env) -> list[gym.Env]:
    """``env``, the env it wraps, and so on down to the unwrapped env."""
    layers = [env]
    while isinstance(layers[-1], gym.Wrapper):
        layers.append(layers[-1].env)
    return layers


def env_rng_states(env: gym.Env) -> dict[str, Any]:
    """States of every ``numpy.random.Generator`` attribute of ``env`` and the envs it wraps,
    keyed ``"<depth>.<attribute>"`` (depth 0 = ``env``); a gymnasium env not seeded yet gives
    ``None`` for its ``_np_random``."""
    out: dict[str, Any] = {}
    for depth, layer in enumerate(_env_layers(env)):
        for name, value in vars(layer).items():
            if isinstance(value, np.random.Generator):
                out[f"{depth}.{name}"] = value.bit_generator.state
            elif name == "_np_random" and value is None:
                out[f"{depth}.{name}"] = None
    return out


def set_env_rng_states(env: gym.Env, states: Mapping[str, Any], where: str = "env") -> None:
    """Put the generators of `env_rng_states` back (a generator missing now is created).

    Raises:
        InvalidInputError: ``env`` has fewer layers than the envs the states came from.
    """
    layers = _env_layers(env)
    for key, state in states.items():
        depth, name = key.split(".", 1)
        if int(depth) >= len(layers):
            raise InvalidInputError(f"{where}: env has no wrapper layer {depth} (state {key!r})")
        layer = layers[int(depth)]
        if state is None:
            setattr(layer, name, None)
            continue
        gen = getattr(layer, name, None)
        if not isinstance(gen, np.random.Generator):
            kind = getattr(np.random, str(state.get("bit_generator")), None)
            if not (isinstance(kind, type) and issubclass(kind, np.random.BitGenerator)):
                raise InvalidInputError(f"{where}: RNG state {key!r} is no numpy bit generator")
            gen = np.random.Generator(kind())
            setattr(layer, name, gen)
        gen.bit_generator.state = state


class TrajectoryRecorder(gym.Wrapper):
    """Records every step ``(obs, action, next_obs, t, episode, terminated, success)`` the
    agent takes (the trajectory buffer D_π of Alg. 1 lines 6, 23); `drain` empties it.

    For checkpoints it also keeps what re-creates the episode in progress: the RNG states of
    the wrapped envs just before its ``reset`` (`env_rng_states`), the reset arguments and the
    actions since (`state_dict` / `load_state_dict` replay them).
    """

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self._rows: list[tuple] = []
        self._obs: np.ndarray | None = None
        self._t = 0
        self._episode = -1
        self._reset_rng: dict[str, Any] = {}
        self._reset_kwargs: dict[str, Any] = {}
        self._actions: list[np.ndarray] = []

    def reset(self, **kwargs):
        self._reset_rng, self._reset_kwargs = env_rng_states(self.env), dict(kwargs)
        self._actions = []
        obs, info = self.env.reset(**kwargs)
        self._obs, self._t = obs, 0
        self._episode += 1
        return obs, info

    def step(self, action):
        self._actions.append(np.array(action, copy=True))
        next_obs, reward, terminated, truncated, info = self.env.step(action)
        act = np.asarray(action, dtype=np.float32).reshape(-1)
        row = (self._obs, act, next_obs, self._t, self._episode, terminated, info["success"])
        self._rows.append(row)
        self._obs, self._t = next_obs, self._t + 1
        return next_obs, reward, terminated, truncated, info

    def drain(self) -> dict[str, np.ndarray]:
        """The recorded rows as arrays (``obs`` (N, D), ``action`` (N, A), ``next_obs``, ``t``,
        ``episode``, ``terminated``, ``success`` (N,)), and forget them."""
        rows, self._rows = self._rows, []
        if not rows:
            raise InvalidInputError("TrajectoryRecorder.drain: no steps were recorded")
        cols = list(zip(*rows, strict=True))
        keys = ("obs", "action", "next_obs", "t", "episode", "terminated", "success")
        return {k: np.asarray(c) for k, c in zip(keys, cols, strict=True)}

    def state_dict(self) -> dict[str, Any]:
        """Pending rows, counters, the current episode's reset RNG states, reset arguments and
        actions (tensors), and the wrapped envs' RNG states now (for a checkpoint)."""
        rows = None
        if self._rows:
            cols = list(zip(*self._rows, strict=True))
            rows = {
                "obs": torch.as_tensor(np.stack(cols[0])),
                "action": torch.as_tensor(np.stack(cols[1])),
                "next_obs": torch.as_tensor(np.stack(cols[2])),
                "t": [int(v) for v in cols[3]],
                "episode": [int(v) for v in cols[4]],
                "terminated": [bool(v) for v in cols[5]],
                "success": [bool(v) for v in cols[6]],
            }
        actions = torch.as_tensor(np.stack(self._actions)) if self._actions else None
        return {
            "rows": rows,
            "obs": None if self._obs is None else torch.as_tensor(np.array(self._obs)),
            "t": self._t,
            "episode": self._episode,
            "reset_rng": self._reset_rng,
            "reset_kwargs": self._reset_kwargs,
            "actions": actions,
            "env_rng": env_rng_states(self.env),
        }

    def load_state_dict(self, state: Mapping[str, Any], where: str = "checkpoint") -> None:
        """Restore `state_dict`: replay the episode in progress on the wrapped env (its RNGs as
        at that episode's reset, the same reset arguments and actions), check that it arrives
        at the saved observation, then set the RNGs as they were at save time.

        Raises:
            InvalidInputError: the replay does not reproduce the saved observation (another
                env, or a non-deterministic one).
        """
        if state["obs"] is not None:
            set_env_rng_states(self.env, state["reset_rng"], where)
            obs, _ = self.env.reset(**dict(state["reset_kwargs"]))
            actions = [] if state["actions"] is None else list(state["actions"].numpy())
            for a in actions:
                obs = self.env.step(a)[0]
            if not np.array_equal(np.asarray(obs), state["obs"].numpy()):
                raise InvalidInputError(
                    f"{where}: replaying the episode in progress ({len(actions)} steps) does not "
                    "reach the saved observation (another env or scenario set?)"
                )
            self._obs = obs
            self._actions = actions
        else:
            self._obs, self._actions = None, []
        set_env_rng_states(self.env, state["env_rng"], where)
        self._reset_rng = dict(state["reset_rng"])
        self._reset_kwargs = dict(state["reset_kwargs"])
        self._t, self._episode = int(state["t"]), int(state["episode"])
        self._rows = []
        rows = state["rows"]
        if rows is not None:
            self._rows = list(
                zip(
                    list(rows["obs"].numpy()),
                    list(rows["action"].numpy()),
                    list(rows["next_obs"].numpy()),
                    rows["t"],
                    rows["episode"],
                    rows["terminated"],
                    rows["success"],
                    strict=True,
                )
            )


@dataclass
class Samples:
    """Weighted feature rows of one side (expert or agent) of the reward update."""

    x: torch.Tensor  # (N, F) standardised φ, absorbing rows appended
    w: torch.Tensor  # (N,) weights of Eq. 6–7 (absorbing rows: γ^{T+1} / M)
    mu: np.ndarray = field(repr=False)  # (F,) μ = w @ x


def weighted_samples(
    feats: TransitionFeatures,
    x: np.ndarray,
    t: np.ndarray,
    episode: np.ndarray,
    terminated: np.ndarray,
    success: np.ndarray,
    gamma: float,
    absorbing: bool,
) -> Samples:
    """Rows and weights of μ (Eq. 6–7) for transitions ``x`` ``(N, F)`` with time steps ``t``,
    episode ids, terminal and success flags ``(N,)``; absorbing states are appended."""
    w = discount_weights(t, episode, gamma)
    x = np.asarray(x, dtype=np.float32)
    if absorbing:
        n_episodes = max(len(np.unique(episode)), 1)
        term = np.flatnonzero(terminated)
        if len(term):
            kinds = np.where(np.asarray(success)[term], 0, 1)
            table = np.stack([feats.absorbing("goal"), feats.absorbing("crash")])
            x = np.concatenate([x, table[kinds]])
            w = np.concatenate([w, np.power(gamma, t[term] + 1.0) / n_episodes])
    mu = feature_expectation(x, w)
    return Samples(torch.as_tensor(x), torch.as_tensor(w, dtype=torch.float32), mu)


STEP_SQUASH = 0.98
"""Per-step rewards of ``terminal="bounds"`` stay 2 % of B inside the absorbing rewards."""


def bounded(r: torch.Tensor, bound: float | None) -> torch.Tensor:
    """``B · tanh(r / B)``: ≈ r for |r| ≪ B, never beyond ±B (identity for ``B = None``)."""
    return r if bound is None else bound * torch.tanh(r / bound)


def reward_values(
    net: torch.nn.Module, x: torch.Tensor, bound: float | None = None, terminal: str = "learned"
) -> tuple[torch.Tensor, torch.Tensor]:
    """Rewards ``(N,)`` of feature rows ``x`` ``(N, F)`` and the network outputs f_θ ``(N,)``.

    ``"bounds"``: ``B (0.98 tanh(f/B) − 1)``, absorbing goal rows 0 and crash rows −2B (the last two
    columns of ``x`` mark them); otherwise `bounded` f_θ for every row (module docstring).
    """
    f = net(x)
    if terminal != "bounds":
        return bounded(f, bound), f
    r = bound * (STEP_SQUASH * torch.tanh(f / bound) - 1.0)  # in [−1.98B, −0.02B]
    r = torch.where(x[:, -2] > 0.5, torch.zeros_like(r), r)
    r = torch.where(x[:, -1] > 0.5, torch.full_like(r, -2.0 * bound), r)
    return r, f


def reward_loss(
    net: torch.nn.Module,
    expert: Samples,
    agent: Samples,
    output_penalty: float,
    bound: float | None = None,
    terminal: str = "learned",
    absorbing_x: torch.Tensor | None = None,
):
    """Negative sample log-likelihood gradient objective (Eq. 9–10) plus the output penalty.

    ``L(θ) = −(Σ_E w r_θ(x) − Σ_π w r_θ(x)) + λ (mean_E f_θ² + mean_π f_θ² [+ Σ_abs f_θ²])``
    with r_θ from `reward_values`; for ``λ = 0``, ``B = None`` and a linear ``f_θ = θ·x``,
    ``−∇L = μ_E − μ_π`` exactly (Eq. 13).

    Args:
        absorbing_x: ``(2, F)`` absorbing rows to penalise too (``"learned"``: they carry large
            weights).

    Returns:
        ``(loss, reward_gap)``: the scalar tensor, and ``Σ_E w r − Σ_π w r`` (float).
    """
    r_e, f_e = reward_values(net, expert.x, bound, terminal)
    r_a, f_a = reward_values(net, agent.x, bound, terminal)
    gap = (expert.w * r_e).sum() - (agent.w * r_a).sum()
    loss = -gap
    if output_penalty > 0:
        penalty = f_e.square().mean() + f_a.square().mean()
        if absorbing_x is not None:
            penalty = penalty + net(absorbing_x).square().sum()
        loss = loss + output_penalty * penalty
    return loss, float(gap.detach())


CHECKPOINT_KIND = "irltp"
"""`checkpoint.save_checkpoint` kind of `IRLTP.save_checkpoint` files."""
STATE_VERSION = 1
"""Layout version of `IRLTP.state_dict` (inside the checkpoint's own schema version)."""


_STATE_KEYS = frozenset(
    {
        "config",
        "goal_radius",
        "expert_sha256",
        "sac",
        "sac_episode",
        "recorder",
        "reward_net",
        "reward_optimizer",
        "history",
        "iteration",
        "converged",
        "selected_iteration",
        "bc_losses",
        "best",
    }
)


def transitions_sha256(tr: Transitions) -> str:
    """SHA-256 of the expert transitions' arrays (to check a resume uses the same experts)."""
    h = hashlib.sha256()
    for name in ("obs", "actions", "next_obs", "terminated", "episode", "t"):
        arr = np.ascontiguousarray(getattr(tr, name))
        h.update(f"{name}{arr.dtype}{arr.shape}".encode())
        h.update(arr.tobytes())
    return h.hexdigest()


def _config_from_dict(d: Mapping[str, Any]) -> IRLTPConfig:
    """`IRLTPConfig` from `dataclasses.asdict` output (lists back to tuples)."""
    d = dict(d)
    for key in ("reward_hidden", "feature_groups", "hidden_sizes"):
        if isinstance(d.get(key), list):
            d[key] = tuple(d[key])
    return IRLTPConfig(**d)


class IRLTP:
    """Algorithm 1 on a corridor-wrapped `HexNav3DEnv` (or a wrapper of it).

    Args:
        env: the training environment; its ``observation_names`` must include the corridor
            features (`envs.corridor.CorridorObservation`).
        expert: the expert demonstrations replayed in the same observation space
            (`transitions.expert_transitions`).
        config: hyper-parameters.
        goal_radius: the env's success radius (m), to tell goal from crash terminals.
    """

    def __init__(
        self, env: gym.Env, expert: Transitions, config: IRLTPConfig, *, goal_radius: float = 1.0
    ):
        self._build(env, expert, config, goal_radius)
        cfg = self.config
        if cfg.expert_init:  # expert-based initialisation
            self.bc_losses = self.agent.pretrain_bc(
                expert.obs, expert.actions, cfg.bc_epochs, objective=cfg.bc_objective
            )
            self.agent.set_bc_data(expert.obs, expert.actions)
            self.agent.prefill(
                {
                    "obs": expert.obs,
                    "action": expert.actions,
                    "next_obs": expert.next_obs,
                    "terminated": expert.terminated,
                }
            )

    def _build(
        self,
        env: gym.Env,
        expert: Transitions,
        config: IRLTPConfig,
        goal_radius: float,
        sac_state: dict | None = None,
        where: str = "IRLTP",
    ) -> None:
        """Everything but the expert-based initialisation; ``sac_state`` (`SAC.save`'s
        content) restores the agent instead of building a fresh one."""
        self.config = cfg = config
        torch.set_num_threads(1)
        names = getattr(env, "observation_names", None) or env.unwrapped.observation_names
        self.features = feats = TransitionFeatures(names, cfg.feature_groups)
        feats.fit(feats.raw(expert.obs, expert.actions, expert.next_obs))
        self._goal_cols = list(feats.layout.goal)
        self.feature_gamma = cfg.gamma if cfg.feature_gamma is None else cfg.feature_gamma
        self.goal_radius = float(goal_radius)
        self.expert = weighted_samples(  # Alg. 1 line 4: μ_E (Eq. 6)
            feats,
            feats(expert.obs, expert.actions, expert.next_obs),
            expert.t,
            expert.episode,
            expert.terminated,
            expert.terminated,  # every stored expert flight ends at the goal
            self.feature_gamma,
            cfg.terminal != "none",
        )
        self.expert_sha256 = transitions_sha256(expert)
        self.recorder = TrajectoryRecorder(env)
        if sac_state is None:
            self.agent = SAC(self.recorder, cfg.sac_config(), reward_fn=self.sac_reward)
        else:
            self.agent = SAC.from_state(
                sac_state, self.recorder, self.sac_reward, restore_episode=False, where=where
            )
            if cfg.expert_init:  # not saved with the agent
                self.agent.set_bc_data(expert.obs, expert.actions)
        self.reward_net = make_reward_net(feats.n_features, cfg.reward_hidden, cfg.seed)
        self.reward_optimizer = torch.optim.Adam(
            self.reward_net.parameters(), cfg.reward_lr, weight_decay=cfg.reward_weight_decay
        )
        self._absorbing_x = torch.as_tensor(
            np.stack([feats.absorbing("goal"), feats.absorbing("crash")])
        )
        self._refresh_absorbing()
        self.history: list[dict[str, float]] = []
        self.converged = False
        self.iteration = 0
        self.selected_iteration: int | None = None
        self.bc_losses: list[float] = []
        self._best: tuple[float, list[torch.Tensor], int] | None = None  # of `train(validate)`
        self.checkpoint_extra: dict = {}
        self._extent = None

    # ------------------------------------------------------------------ rewards
    def _refresh_absorbing(self) -> None:
        cfg = self.config
        with torch.no_grad():
            r, _ = reward_values(self.reward_net, self._absorbing_x, cfg.reward_bound, cfg.terminal)
            r = r.double().numpy()
        if not np.isfinite(r).all():
            raise DivergenceError(
                f"absorbing-state reward is not finite at outer iteration {self.iteration}"
            )
        self._r_goal, self._r_crash = float(r[0]), float(r[1])

    def reward(self, obs: np.ndarray, action: np.ndarray, next_obs: np.ndarray) -> np.ndarray:
        """r_θ(φ(s), a) ``(N,)`` of transition batches (bounded; no terminal term)."""
        x = torch.as_tensor(self.features(obs, action, next_obs))
        with torch.no_grad():
            r, _ = reward_values(self.reward_net, x, self.config.reward_bound, self.config.terminal)
            return r.numpy()

    def sac_reward(
        self, obs: np.ndarray, action: np.ndarray, next_obs: np.ndarray, terminated: np.ndarray
    ) -> np.ndarray:
        """The reward SAC learns from (Alg. 1 line 12): r_θ, plus on terminal transitions the
        absorbing state's value γ r_abs / (1 − γ) (module docstring)."""
        r = self.reward(obs, action, next_obs)
        if not np.isfinite(r).all():
            raise DivergenceError(
                f"reward network output is not finite at env step {self.agent.num_timesteps} "
                f"(outer iteration {self.iteration})"
            )
        if self.config.terminal == "none":
            return r
        terminated = np.asarray(terminated, bool)
        if terminated.any():
            at_goal = self._at_goal(next_obs[terminated])
            value = np.where(at_goal, self._r_goal, self._r_crash)
            gamma = self.config.gamma
            r = r.copy()
            r[terminated] += gamma / (1.0 - gamma) * value
        return r

    def _at_goal(self, next_obs: np.ndarray) -> np.ndarray:
        """Whether each observation is within the goal radius (from the goal-vector columns)."""
        if self._extent is None:
            low, high = self.recorder.unwrapped.scenario.world.bounds
            self._extent = (high - low).astype(np.float64)
        gap = np.asarray(next_obs, dtype=np.float64)[:, self._goal_cols] * self._extent
        return np.linalg.norm(gap, axis=1) <= self.goal_radius + 1e-3

    # ------------------------------------------------------------------ Algorithm 1
    def agent_samples(self, rows: dict[str, np.ndarray]) -> Samples:
        """μ_π's weighted rows (Eq. 7) of the trajectories recorded in one outer iteration."""
        x = self.features(rows["obs"], rows["action"], rows["next_obs"])
        return weighted_samples(
            self.features,
            x,
            rows["t"],
            rows["episode"],
            rows["terminated"],
            rows["success"],
            self.feature_gamma,
            self.config.terminal != "none",
        )

    def update_reward(self, agent: Samples) -> dict[str, float]:
        """Alg. 1 line 28: ``reward_steps`` Adam steps on `reward_loss` (Eq. 10, 13)."""
        gap = float("nan")
        for _ in range(self.config.reward_steps):
            loss, gap = reward_loss(
                self.reward_net,
                self.expert,
                agent,
                self.config.output_penalty,
                self.config.reward_bound,
                self.config.terminal,
                self._absorbing_x if self.config.terminal == "learned" else None,
            )
            if not torch.isfinite(loss):
                raise DivergenceError(
                    f"reward loss is not finite at outer iteration {self.iteration}"
                )
            self.reward_optimizer.zero_grad(set_to_none=True)
            loss.backward()
            self.reward_optimizer.step()
        self._refresh_absorbing()
        return {"reward_loss": float(loss.detach()), "reward_gap": gap}

    def outer_iteration(self) -> dict[str, float]:
        """One outer iteration: K SAC steps, μ_π, reward update; returns its log row."""
        cfg, t0 = self.config, time.perf_counter()
        episodes_before = len(self.agent.episode_returns)
        self.agent.learn(cfg.steps_per_iteration, progress=False)  # lines 7–24
        rows = self.recorder.drain()
        agent = self.agent_samples(rows)  # lines 25–26
        feature_gap = float(np.linalg.norm(self.expert.mu - agent.mu))  # Eq. 14
        self.iteration += 1
        log = {"iteration": self.iteration, "env_steps": self.agent.num_timesteps}
        log["feature_gap"] = feature_gap
        if feature_gap <= cfg.epsilon:
            self.converged = True
            with torch.no_grad():
                _, log["reward_gap"] = reward_loss(
                    self.reward_net, self.expert, agent, 0.0, cfg.reward_bound, cfg.terminal
                )
        else:
            log.update(self.update_reward(agent))  # lines 27–28
        ends = rows["terminated"].astype(bool)
        finished = len(self.agent.episode_returns) - episodes_before
        losses = self.agent.last_losses
        log.update(
            {
                "episodes": finished,
                "terminal_success": float(np.mean(rows["success"][ends])) if ends.any() else 0.0,
                "critic_loss": float(losses.get("critic", float("nan"))),
                "actor_loss": float(losses.get("actor", float("nan"))),  # none during warm-up
                "alpha": self.agent.alpha,
                "r_goal": self._r_goal,
                "r_crash": self._r_crash,
                "seconds": time.perf_counter() - t0,
            }
        )
        for key in ("feature_gap", "reward_gap"):
            if not math.isfinite(log[key]):
                raise DivergenceError(f"{key} is not finite at outer iteration {self.iteration}")
        self.history.append(log)
        return log

    def train(
        self,
        progress: bool = False,
        validate: Callable[[Callable[[np.ndarray], np.ndarray]], float] | None = None,
        callback: Callable[[IRLTP, dict[str, float]], bool | None] | None = None,
        logger: ScalarLogger | None = None,
    ) -> IRLTP:
        """Alg. 1 lines 5–29: outer iterations until ‖μ_E − μ_π‖₂ ≤ ε or the budget.

        A trainer restored by `load_checkpoint` continues where the saved one stopped (its
        iteration, best policy so far and episode in progress).

        Args:
            progress: show a tqdm bar (with an ETA) over the outer iterations.
            validate: optional ``validate(predict) -> score`` on *training* scenarios, called
                before the first and after every outer iteration; the policy that scored best
                (the latest among ties) is kept at the end (model selection: the held-out
                scenarios are never seen). Without it the last policy is kept.
            callback: optional ``callback(trainer, log)`` after every outer iteration (after
                its validation), e.g. to `save_checkpoint`; returning ``False`` pauses: the loop
                stops *without* selecting the best policy, so calling `train` again (or
                resuming a checkpoint) continues the same run.
            logger: a `training_log.ScalarLogger`: each outer iteration's log (feature gap,
                reward loss, r_goal/r_crash, α, validation, ...) at its env step.
        """
        from tqdm.auto import tqdm

        if validate is not None and self._best is None:
            self._best = (validate(self.agent.predict), self._actor_state(), self.iteration)
        total = self.config.outer_iterations
        bar = tqdm(
            total=total, initial=min(self.iteration, total), desc="IRL-TP", disable=not progress
        )
        try:
            while (
                self.iteration < self.config.outer_iterations
                and not self.converged
                and not self.stalled
            ):
                log = self.outer_iteration()
                if validate is not None:
                    log["validation"] = score = validate(self.agent.predict)
                    if score >= self._best[0]:
                        self._best = (score, self._actor_state(), self.iteration)
                if logger is not None:
                    logger.log(log["env_steps"], log)
                bar.update(1)
                bar.set_postfix(gap=f"{log['feature_gap']:.3f}", alpha=f"{log['alpha']:.3f}")
                if callback is not None and callback(self, log) is False:
                    return self
        finally:
            bar.close()
        if self._best is not None:
            with torch.no_grad():  # in place: SAC's numpy inference views the same memory
                for param, saved in zip(self.agent.actor.parameters(), self._best[1], strict=True):
                    param.copy_(saved)
            self.selected_iteration = self._best[2]
        return self

    @property
    def stalled(self) -> bool:
        """Early stopping: `IRLTPConfig.patience` outer iterations have passed since the best
        validation score (ties count as new bests)."""
        patience = self.config.patience
        return (
            patience is not None
            and self._best is not None
            and (self.iteration - self._best[2] >= patience)
        )

    # ------------------------------------------------------------------ checkpoints
    def check_finite(self) -> None:
        """Raise `DivergenceError` naming the first non-finite weight (actor, critics, targets,
        reward network): a diverged state must never replace a good checkpoint."""
        modules = (
            ("actor", self.agent.actor),
            ("critic", self.agent.critic),
            ("critic_target", self.agent.critic_target),
            ("reward_net", self.reward_net),
        )
        for prefix, module in modules:
            for name, p in module.state_dict().items():
                if not torch.isfinite(p).all():
                    raise DivergenceError(
                        f"network weight {prefix}.{name} is not finite at outer iteration "
                        f"{self.iteration} (env step {self.agent.num_timesteps})"
                    )

    def state_dict(self) -> dict[str, Any]:
        """The whole training state (tensors, numbers, strings, containers): config, SAC (weights,
        optimisers, log α and its Adam, replay buffer, RNGs, counters, returns), the episode in
        progress (`TrajectoryRecorder.state_dict`), reward network and its Adam, history,
        iteration, convergence, model-selection state."""
        agent = self.agent
        with tempfile.TemporaryDirectory(prefix="irltp-sac-") as tmp:
            agent.save(Path(tmp) / "agent.pt")
            sac = torch.load(Path(tmp) / "agent.pt", map_location="cpu", weights_only=True)
        last_obs = agent.last_obs
        best = self._best
        return {
            "version": STATE_VERSION,
            "config": dataclasses.asdict(self.config),
            "goal_radius": self.goal_radius,
            "expert_sha256": self.expert_sha256,
            "sac": sac,
            "sac_episode": {
                "obs": None if last_obs is None else torch.as_tensor(np.array(last_obs)),
                "return": float(agent.episode_return),
                "length": int(agent.episode_length),
                "last_losses": {k: float(v) for k, v in agent.last_losses.items()},
            },
            "recorder": self.recorder.state_dict(),
            "reward_net": self.reward_net.state_dict(),
            "reward_optimizer": self.reward_optimizer.state_dict(),
            "history": [dict(h) for h in self.history],
            "iteration": self.iteration,
            "converged": self.converged,
            "selected_iteration": self.selected_iteration,
            "bc_losses": [float(x) for x in self.bc_losses],
            "best": None
            if best is None
            else {"score": float(best[0]), "actor": list(best[1]), "iteration": int(best[2])},
            "extra": dict(self.checkpoint_extra),
        }

    def save_checkpoint(
        self, path: str | os.PathLike, extra: Mapping[str, Any] | None = None
    ) -> Path:
        """Write `state_dict` and the global RNG states atomically (`checkpoint.save_checkpoint`,
        kind `CHECKPOINT_KIND`). Call it between outer iterations (e.g. from `train`'s
        ``callback``); resuming with `load_checkpoint` then gives bit-identical results to a run
        that was never interrupted.

        Args:
            path: the file (its folder must exist); replaced only once the new one is complete.
            extra: the caller's own state (tensors, numbers, strings, containers), returned by
                `load_checkpoint` as ``checkpoint_extra``.

        Raises:
            DivergenceError: a network weight is NaN/inf (the previous file is kept).
        """
        from irltp_lite.checkpoint import save_checkpoint

        self.check_finite()
        if extra is not None:
            self.checkpoint_extra = dict(extra)
        return save_checkpoint(path, self.state_dict(), kind=CHECKPOINT_KIND)

    @classmethod
    def load_checkpoint(
        cls,
        path: str | os.PathLike,
        env: gym.Env,
        expert: Transitions,
        *,
        restore_global_rng: bool = True,
    ) -> IRLTP:
        """Rebuild a trainer saved by `save_checkpoint` on a fresh ``env`` built like the saved
        one (same wrappers and scenarios) and the same ``expert`` transitions.

        The episode in progress is replayed on ``env`` (`TrajectoryRecorder.load_state_dict`);
        with ``restore_global_rng`` the global Python and torch RNGs are set as at save time.

        Raises:
            InvalidInputError: missing, truncated or corrupt file, another kind, other expert
                transitions, or an env that does not replay the saved episode (one line naming
                the file).
            SchemaVersionError: another checkpoint or IRL-TP state version.
        """
        from irltp_lite.checkpoint import load_checkpoint, restore_rng_states

        ckpt = load_checkpoint(path, kind=CHECKPOINT_KIND)
        trainer = cls.from_state(ckpt.state, env, expert, where=f"checkpoint {ckpt.path}")
        if restore_global_rng:
            restore_rng_states(ckpt.rng)
        return trainer

    @classmethod
    def from_state(
        cls, state: Mapping[str, Any], env: gym.Env, expert: Transitions, where: str = "state"
    ) -> IRLTP:
        """A trainer from `state_dict`'s content (see `load_checkpoint`)."""
        if state.get("version") != STATE_VERSION:
            raise SchemaVersionError(
                f"{where}: IRL-TP state version {state.get('version')!r}, this irltp_lite "
                f"reads {STATE_VERSION}"
            )
        missing = sorted(_STATE_KEYS - set(state))
        if missing:
            raise InvalidInputError(f"{where}: IRL-TP state lacks {', '.join(missing)}")
        try:
            config = _config_from_dict(state["config"])
        except (TypeError, KeyError) as err:
            raise InvalidInputError(f"{where}: bad IRL-TP config ({err})") from None
        if transitions_sha256(expert) != state["expert_sha256"]:
            raise InvalidInputError(
                f"{where}: was trained on other expert transitions than the ones given"
            )
        trainer = cls.__new__(cls)
        trainer._build(env, expert, config, state["goal_radius"], state["sac"], where)
        agent = trainer.agent
        trainer.reward_net.load_state_dict(state["reward_net"])
        trainer.reward_optimizer.load_state_dict(state["reward_optimizer"])
        trainer._refresh_absorbing()
        trainer.history = [dict(h) for h in state["history"]]
        trainer.iteration = int(state["iteration"])
        trainer.converged = bool(state["converged"])
        sel = state["selected_iteration"]
        trainer.selected_iteration = None if sel is None else int(sel)
        trainer.bc_losses = [float(x) for x in state["bc_losses"]]
        best = state["best"]
        if best is not None:
            trainer._best = (float(best["score"]), list(best["actor"]), int(best["iteration"]))
        trainer.checkpoint_extra = dict(state.get("extra") or {})
        trainer.recorder.load_state_dict(state["recorder"], where)
        episode = state["sac_episode"]
        if episode["obs"] is not None:
            if not np.array_equal(np.asarray(trainer.recorder._obs), episode["obs"].numpy()):
                raise InvalidInputError(f"{where}: the agent's and the recorder's episodes differ")
            agent.last_obs = trainer.recorder._obs
        agent.episode_return, agent.episode_length = (
            float(episode["return"]),
            int(episode["length"]),
        )
        agent.last_losses = {k: torch.tensor(v) for k, v in episode["last_losses"].items()}
        return trainer

    def _actor_state(self) -> list[torch.Tensor]:
        return [p.detach().clone() for p in self.agent.actor.parameters()]

    def predict(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic action of the trained policy (SAC's numpy path)."""
        return self.agent.predict(obs)
