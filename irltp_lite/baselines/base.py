"""What every learning method shares: the training setup, its scenarios, and the training log.

Every learner trains on the same scenario seeds (`TrainSetup.train_seeds`, disjoint from the
harness's held-out ones), records each training episode's success and *task* return (the
hand-made reward of `envs.rewards.HandMadeReward`, whatever reward the learner optimises: this
is what Fig. 4 and the abstract's reward ratios compare), and ends as a `TrainedMethod` that the
evaluation harness scores.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from irltp_lite.envs.disturbances import DisturbanceConfig, resolve_disturbance
from irltp_lite.errors import InvalidInputError
from irltp_lite.evaluate import Method
from irltp_lite.experts import scenario_seeds
from irltp_lite.world import resolve_density


@dataclass(frozen=True)
class TrainSetup:
    """Scenarios and budgets of training.

    Attributes:
        shape: grid of the training scenarios.
        density: obstacle preset or ρ.
        n_scenarios: number of distinct training scenarios (also the number of expert demos).
        seed: master seed of the scenarios, the learners and their networks.
        env_steps: environment steps each learner may take.
        hidden_sizes: hidden layers of the policy/value/reward networks.
        batch_size: mini-batch size of the learners.
        max_steps: step limit of a training episode.
        disturbance: ``"calm"``, ``"gusty"`` or a `DisturbanceConfig` of the continuous training
            env (`irltp_lite.envs.disturbances`); the discrete env has no flight to disturb.
    """

    shape: tuple[int, int, int] = (10, 10, 5)
    density: str | float = "dense"
    n_scenarios: int = 500
    seed: int = 0
    env_steps: int = 50_000
    hidden_sizes: tuple[int, ...] = (128, 128)
    batch_size: int = 128
    max_steps: int = 400
    disturbance: str | DisturbanceConfig = "calm"

    def __post_init__(self) -> None:
        resolve_disturbance(self.disturbance)
        resolve_density(self.density)
        for name in ("n_scenarios", "env_steps", "batch_size", "max_steps"):
            if getattr(self, name) < 1:
                raise InvalidInputError(
                    f"TrainSetup.{name} must be >= 1, got {getattr(self, name)}"
                )
        if not self.hidden_sizes or min(self.hidden_sizes) < 1:
            raise InvalidInputError(
                f"TrainSetup.hidden_sizes must be positive, got {self.hidden_sizes}"
            )

    def train_seeds(self) -> np.ndarray:
        """Scenario seeds of training (`experts.scenario_seeds`, as the expert demonstrations)."""
        return scenario_seeds(self.n_scenarios, self.seed)


@dataclass
class TrainLog:
    """Per training episode: success and task return; plus totals."""

    success: list[bool] = field(default_factory=list)
    task_return: list[float] = field(default_factory=list)
    env_steps: int = 0
    seconds: float = 0.0
    kept_episodes: int | None = None
    """Training episodes behind the policy that was kept, when model selection kept an earlier
    one than the last (IRL-TP); None: all of them."""

    @property
    def episodes(self) -> int:
        return len(self.success)

    @property
    def kept_success(self) -> list[bool]:
        """Success flags of the episodes behind the kept policy (what convergence is read on)."""
        return self.success if self.kept_episodes is None else self.success[: self.kept_episodes]


class TrainScenarios(gym.Wrapper):
    """Each ``reset`` flies one of the training scenarios, drawn with the wrapper's own RNG."""

    def __init__(self, env: gym.Env, seeds: np.ndarray, seed: int = 0):
        super().__init__(env)
        self.seeds = np.asarray(seeds, dtype=np.int64)
        self.rng = np.random.default_rng(seed)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        options = dict(options or {})
        options.setdefault("scenario_seed", int(self.seeds[self.rng.integers(len(self.seeds))]))
        return self.env.reset(seed=seed, options=options)


class EpisodeRecorder(gym.Wrapper):
    """Records every finished episode's success and task return into a `TrainLog`.

    The task return is ``info["task_reward"]`` when the inner env provides it, else the env's
    own reward (the hand-made default unless a learned reward was passed to the env).
    """

    def __init__(self, env: gym.Env, log: TrainLog):
        super().__init__(env)
        self.log = log
        self._return = 0.0

    def reset(self, **kwargs):
        self._return = 0.0
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._return += float(info.get("task_reward", reward))
        self.log.env_steps += 1
        if terminated or truncated:
            self.log.success.append(bool(info["success"]))
            self.log.task_return.append(self._return)
            self._return = 0.0
        return obs, reward, terminated, truncated, info


def train_env(setup: TrainSetup, log: TrainLog, *, discrete: bool = False, **env_kwargs) -> gym.Env:
    """The training environment: `HexNav3D-v0` (or the discrete one) over the training scenarios,
    recording episodes into ``log``."""
    from irltp_lite.envs.hexnav3d import HexNav3DDiscreteEnv, HexNav3DEnv

    if discrete:
        env = HexNav3DDiscreteEnv(
            setup.shape, setup.density, max_steps=setup.max_steps, **env_kwargs
        )
    else:
        env_kwargs.setdefault("disturbance", setup.disturbance)
        env = HexNav3DEnv(setup.shape, setup.density, max_steps=setup.max_steps, **env_kwargs)
    return EpisodeRecorder(TrainScenarios(env, setup.train_seeds(), setup.seed), log)


@dataclass
class TrainedMethod:
    """A trained learner as the harness sees it, with its training log and, for a control
    policy, the single-observation inference call that Table 2 times."""

    method: Method
    log: TrainLog
    predict_one: Callable[[np.ndarray], np.ndarray] | None = None
