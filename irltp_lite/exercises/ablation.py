"""Exercises 5 and 6 checkers: the entropy ablation (SAC's automatic vs fixed temperature α,
IRL-TP §3.3, Eq. 11) and the reward-feature ablation (the clearance/risk features of φ(s), §3.2).

The full ablations (`irltp ablate entropy|features`, `irltp_lite.ablations`) train IRL-TP for
minutes per variant; these exercises keep the same questions at a size a checker can re-run in
seconds: SAC on a 2-D point-reaching task (`ReachEnv`), and the soft-optimal MaxEnt planner on
small dense hex scenarios flown by the one evaluation harness (`irltp_lite.evaluate`).
Each checker verifies the result's structure, re-measures configurations with the same seeds
(so the numbers must really be measured, following the protocol in the exercise), then checks
the qualitative fact the ablation is about.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from irltp_lite.exercises.core import ExerciseFailed
from irltp_lite.metrics import smoothness
from irltp_lite.rl.config import SACConfig

# ------------------------------------------------------------------ exercise 5: entropy ablation


class ReachEnv(gym.Env):
    """2-D point reaching: fly from a point on the circle of radius 0.8 to the origin.

    Action space: ``Box(-1, 1, (2,))``, a velocity command; the point moves ``0.15 · a`` a step.
    Observation space: ``Box(-2, 2, (2,))``, the position (the goal is the origin).
    Rewards: ``−‖p‖`` each step, ``+1`` on arrival (``‖p‖ < 0.15``).
    Episode end: terminated on arrival (``info["success"]``), truncated after ``max_steps``.
    """

    def __init__(self, max_steps: int = 20) -> None:
        self.observation_space = gym.spaces.Box(-2.0, 2.0, (2,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.max_steps = max_steps
        self._p, self._t = np.zeros(2), 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        angle = self.np_random.uniform(0.0, 2.0 * np.pi)
        self._p, self._t = 0.8 * np.array([np.cos(angle), np.sin(angle)]), 0
        return self._p.astype(np.float32), {}

    def step(self, action):
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        self._p = np.clip(self._p + 0.15 * a, -2.0, 2.0)
        self._t += 1
        dist = float(np.linalg.norm(self._p))
        success = dist < 0.15
        reward = -dist + (1.0 if success else 0.0)
        return (
            self._p.astype(np.float32),
            reward,
            success,
            self._t >= self.max_steps,
            {"success": success},
        )


ALPHAS: dict[str, float | str] = {
    "alpha_auto": "auto",
    "alpha_0": 0.0,
    "alpha_0.05": 0.05,
    "alpha_0.2": 0.2,
}
"""The variants of `irltp_lite.ablations.variants("entropy")`: name -> `SACConfig.alpha`."""
ENTROPY_METRICS = ("success", "return", "smoothness", "exploration")


@dataclass(frozen=True)
class EntropyAblationConfig:
    """Budget and protocol of exercise 5 (defaults: the quick mode, a few seconds a variant)."""

    train_steps: int = 300
    """Env steps of ``SAC.learn`` per variant."""
    eval_episodes: int = 5
    """Deterministic evaluation episodes, reset with seeds ``seed + 1000 + k``."""
    samples: int = 64
    """Stochastic actions drawn at each `exploration_grid` point."""
    seed: int = 0
    """`SACConfig.seed` of every variant."""
    sac: SACConfig = field(
        default_factory=lambda: SACConfig(
            gamma=0.9,
            hidden_sizes=(32, 32),
            batch_size=64,
            buffer_size=5000,
            learning_starts=100,
            lr=3e-3,
        )
    )
    """Base SAC hyper-parameters; each variant replaces ``alpha`` and ``seed``."""


def exploration_grid() -> np.ndarray:
    """``(16, 2)`` start-circle observations where the policy's action spread is measured."""
    angles = np.linspace(0.0, 2.0 * np.pi, 16, endpoint=False)
    return (0.8 * np.stack([np.cos(angles), np.sin(angles)], axis=1)).astype(np.float32)


def measure_entropy_variant(alpha: float | str, config: EntropyAblationConfig) -> dict[str, float]:
    """The reference measurement of one variant (the protocol of exercise 5)."""
    from irltp_lite.rl import SAC

    agent = SAC(ReachEnv(), dataclasses.replace(config.sac, alpha=alpha, seed=config.seed))
    agent.learn(config.train_steps, progress=False)
    env, successes, returns, smooth = ReachEnv(), [], [], []
    for k in range(config.eval_episodes):
        obs, _ = env.reset(seed=config.seed + 1000 + k)
        actions, total, info, done = [], 0.0, {}, False
        while not done:
            action = agent.predict(obs, deterministic=True)
            actions.append(action)
            obs, reward, terminated, truncated, info = env.step(action)
            total, done = total + reward, terminated or truncated
        successes.append(float(info["success"]))
        returns.append(total)
        smooth.append(smoothness(np.array(actions)))
    grid = exploration_grid()
    samples = agent.predict(np.repeat(grid, config.samples, axis=0), deterministic=False)
    spread = samples.reshape(len(grid), config.samples, -1).std(axis=1).mean()
    return {
        "success": float(np.mean(successes)),
        "return": float(np.mean(returns)),
        "smoothness": float(np.mean(smooth)),
        "exploration": float(spread),
    }


def _check_structure(
    name: str, result: object, variants: tuple[str, ...], metrics: tuple[str, ...]
) -> dict[str, dict[str, float]]:
    if not isinstance(result, dict) or set(result) != set(variants):
        got = sorted(result) if isinstance(result, dict) else type(result).__name__
        raise ExerciseFailed(
            f"{name}: return a dict with exactly the keys {list(variants)}, got {got}"
        )
    for variant in variants:
        row = result[variant]
        if not isinstance(row, dict) or set(row) != set(metrics):
            got = sorted(row) if isinstance(row, dict) else type(row).__name__
            raise ExerciseFailed(
                f"{name}: result[{variant!r}] must be a dict with the keys "
                f"{list(metrics)}, got {got}"
            )
        for metric in metrics:
            value = row[metric]
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float | np.floating)
                or not math.isfinite(float(value))
            ):
                raise ExerciseFailed(
                    f"{name}: result[{variant!r}][{metric!r}] must be a finite "
                    f"number, got {value!r}"
                )
    return {v: {m: float(result[v][m]) for m in metrics} for v in variants}


def _compare(name: str, variant: str, got: dict, want: dict, tolerances: dict, hints: dict) -> None:
    for metric, rtol in tolerances.items():
        if not math.isclose(got[metric], want[metric], rel_tol=rtol, abs_tol=1e-6):
            raise ExerciseFailed(
                f"{name}: result[{variant!r}][{metric!r}] = {got[metric]:.6g} but re-running "
                f"that variant with the same seed gives {want[metric]:.6g}; {hints[metric]}"
            )


ENTROPY_HINTS = {
    "success": "train config.train_steps steps with SACConfig seed=config.seed and alpha as in "
    "ALPHAS, then fly eval_episodes deterministic episodes on a fresh ReachEnv reset "
    "with seed=config.seed + 1000 + k; success = the fraction with info['success']",
    "return": "the return is the undiscounted sum of rewards of each deterministic evaluation "
    "episode (reset seed=config.seed + 1000 + k), averaged over the episodes",
    "smoothness": "smoothness = metrics.smoothness of each evaluation episode's (T, 2) "
    "actions, averaged over the episodes",
    "exploration": "exploration = the std of config.samples stochastic actions "
    "(predict(..., deterministic=False)) at each exploration_grid() point, "
    "averaged over points and action dimensions",
}


def check_entropy_ablation(fn: Callable, *, seed: int = 0) -> int:
    """Run ``fn(EntropyAblationConfig(seed=seed)) -> {variant: {metric: float}}``, re-measure
    ``alpha_0.2`` and check that α = 0 explores less than α = 0.2."""
    config = EntropyAblationConfig(seed=seed)
    name = "entropy_ablation"
    result = _check_structure(name, fn(config), tuple(ALPHAS), ENTROPY_METRICS)
    rows = [tuple(result[v].values()) for v in ALPHAS]
    if len(set(rows)) < len(rows):
        raise ExerciseFailed(
            f"{name}: two variants gave exactly the same numbers: build each "
            "agent with dataclasses.replace(config.sac, alpha=ALPHAS[name], "
            "seed=config.seed), a new SAC per variant"
        )
    if result["alpha_0.2"]["exploration"] < 1e-6:
        raise ExerciseFailed(
            f"{name}: exploration is 0 even with α = 0.2: draw the actions with "
            "predict(obs, deterministic=False); the deterministic action has "
            "no spread"
        )
    want = measure_entropy_variant(ALPHAS["alpha_0.2"], config)
    tolerances = {"success": 1e-6, "return": 1e-4, "smoothness": 1e-4, "exploration": 0.15}
    _compare(name, "alpha_0.2", result["alpha_0.2"], want, tolerances, ENTROPY_HINTS)
    if not result["alpha_0"]["exploration"] < result["alpha_0.2"]["exploration"]:
        raise ExerciseFailed(
            f"{name}: α = 0 explores as much as α = 0.2 ({result['alpha_0']['exploration']:.3g} "
            f">= {result['alpha_0.2']['exploration']:.3g}); without the entropy bonus the policy's "
            "spread collapses: is alpha_0 really trained with alpha=0.0?"
        )
    return len(ALPHAS)
