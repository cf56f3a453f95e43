"""Exercise 5 checker: the entropy ablation, SAC's automatic vs fixed temperature α on the UAV
task (IRL-TP §3.3, Eqs. 11–12).

SAC trains a point-mass UAV (`envs.hexnav3d.HexNav3DEnv`, the environment's hand-made reward)
to fly between hexagonal prisms to a goal cell in one small fixed world, once per variant of
`ALPHAS` and per seed of `EntropyAblationConfig.seeds`. Per run: success of one deterministic
flight, state coverage during training (distinct cells visited / free cells), the policy's
action spread along that flight, its action jerk (mean ‖a_{t+1} − a_t‖: higher is jerkier)
and where α ends. The checker re-runs one variant on one seed, prints the table of means with
95 % Student-t intervals, and verifies only the facts that held on every seed measured
(`benchmarks/bench_ablations.py`): α = 0 leaves a narrower policy than α = 0.2, and the
automatic α ends below its initial value.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from irltp_lite.envs.hexnav3d import HexNav3DEnv
from irltp_lite.exercises.core import ExerciseFailed
from irltp_lite.experiments.metrics import smoothness
from irltp_lite.experiments.sweep.merge import t_interval
from irltp_lite.geo.world import make_scenario
from irltp_lite.rl import SAC
from irltp_lite.rl.config import SACConfig

ALPHAS: dict[str, float | str] = {
    "alpha_auto": "auto",
    "alpha_0": 0.0,
    "alpha_0.05": 0.05,
    "alpha_0.2": 0.2,
}
"""The variants of `irltp_lite.experiments.ablations.variants("entropy")`: name -> `SACConfig.alpha`."""
ENTROPY_METRICS = ("success", "coverage", "action_spread", "action_jerk", "final_alpha")


@dataclass(frozen=True)
class EntropyAblationConfig:
    """World, budget and protocol of exercise 5 (defaults: the standard mode)."""

    train_steps: int = 6000
    """Env steps of ``SAC.learn`` per run (about 20 s CPU)."""
    seeds: tuple[int, ...] = (0, 1, 2)
    """`SACConfig.seed` of the runs of every variant."""
    shape: tuple[int, int, int] = (4, 4, 2)
    density: str = "simple"
    world_seed: int = 0
    """`world.make_scenario` seed of the one world, start and goal."""
    max_steps: int = 60
    """Episode step limit."""
    samples: int = 32
    """Stochastic actions drawn at each state of the evaluation flight (``action_spread``)."""
    sac: SACConfig = field(
        default_factory=lambda: SACConfig(
            hidden_sizes=(64, 64), batch_size=64, lr=1e-3, buffer_size=20_000
        )
    )
    """Base SAC hyper-parameters; each run replaces ``alpha`` and ``seed``."""

    @classmethod
    def for_mode(cls) -> EntropyAblationConfig:
        """Quick (``IRLTP_QUICK=1``: 2 seeds × 800 steps), standard, or ``IRLTP_FULL=1`` (5 seeds
        × 20 000 steps)."""
        if os.environ.get("IRLTP_QUICK") == "1":
            return cls(train_steps=800, seeds=(0, 1))
        if os.environ.get("IRLTP_FULL") == "1":
            return cls(train_steps=20_000, seeds=(0, 1, 2, 3, 4))
        return cls()


class CellCoverage(gym.Wrapper):
    """Records every free hex cell the UAV reaches (``cells``, a set of ``(col, row, level)``)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.cells: set[tuple[int, ...]] = set()

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        env = self.env.unwrapped
        cell = env.layout.point_to_cell(np.asarray(info["position"])[None])[0]
        if env.scenario.world.is_free(cell):
            self.cells.add(tuple(int(c) for c in cell))
        return obs, reward, terminated, truncated, info


def ablation_env(config: EntropyAblationConfig) -> gym.Env:
    """The exercise's `HexNav3DEnv`, fixed to the world, start and goal of ``config``."""

    sc = make_scenario(config.shape, config.density, config.world_seed)
    return HexNav3DEnv(world=sc.world, start=sc.start, goal=sc.goal, max_steps=config.max_steps)


def measure_entropy_run(
    alpha: float | str, seed: int, config: EntropyAblationConfig
) -> dict[str, float]:
    """The reference measurement of one variant and seed (the protocol of exercise 5)."""

    env = CellCoverage(ablation_env(config))
    agent = SAC(env, dataclasses.replace(config.sac, alpha=alpha, seed=seed))
    agent.learn(config.train_steps, progress=False)
    free = int((~env.unwrapped.scenario.world.occupancy).sum())
    flight = ablation_env(config)
    obs, info = flight.reset(seed=seed)
    states, actions, done = [], [], False
    while not done:
        states.append(obs)
        actions.append(agent.predict(obs, deterministic=True))
        obs, _, terminated, truncated, info = flight.step(actions[-1])
        done = terminated or truncated
    states = np.asarray(states)
    draws = agent.predict(np.repeat(states, config.samples, axis=0), deterministic=False)
    return {
        "success": float(info["success"]),
        "coverage": len(env.cells) / free,
        "action_spread": float(draws.reshape(len(states), config.samples, -1).std(axis=1).mean()),
        "action_jerk": smoothness(np.asarray(actions)),
        "final_alpha": float(agent.alpha),
    }


def entropy_table(runs: dict[str, list[dict[str, float]]]) -> str:
    """Markdown table: per variant, each metric's mean ± 95 % t half-width over the seeds."""
    lines = ["| variant | " + " | ".join(ENTROPY_METRICS) + " |", "|---" * 6 + "|"]
    for variant, rows in runs.items():
        cells = []
        for metric in ENTROPY_METRICS:
            mean, half = t_interval(np.array([r[metric] for r in rows]))
            cells.append(f"{mean:.3f}" + ("" if math.isnan(half) else f" ± {half:.3f}"))
        lines.append(f"| {variant} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _structure(result: object, config: EntropyAblationConfig) -> dict[str, list[dict]]:
    name = "entropy_ablation"
    if not isinstance(result, dict) or set(result) != set(ALPHAS):
        got = sorted(result) if isinstance(result, dict) else type(result).__name__
        raise ExerciseFailed(
            f"{name}: return a dict with exactly the keys {list(ALPHAS)}, got {got}"
        )
    out = {}
    for variant in ALPHAS:
        rows = result[variant]
        if not isinstance(rows, list) or len(rows) != len(config.seeds):
            raise ExerciseFailed(
                f"{name}: result[{variant!r}] must be a list of one dict per seed in "
                f"config.seeds ({len(config.seeds)}), got {type(rows).__name__}"
            )
        for row in rows:
            if not isinstance(row, dict) or set(row) != set(ENTROPY_METRICS):
                got = sorted(row) if isinstance(row, dict) else type(row).__name__
                raise ExerciseFailed(
                    f"{name}: each row of result[{variant!r}] needs the keys "
                    f"{list(ENTROPY_METRICS)}, got {got}"
                )
            for metric in ENTROPY_METRICS:
                value = row[metric]
                if (
                    isinstance(value, bool)
                    or not isinstance(value, int | float | np.floating)
                    or not math.isfinite(float(value))
                ):
                    raise ExerciseFailed(
                        f"{name}: result[{variant!r}] {metric!r} must be a finite number, "
                        f"got {value!r}"
                    )
        out[variant] = [{m: float(r[m]) for m in ENTROPY_METRICS} for r in rows]
    return out


HINTS = {
    "success": "train config.train_steps steps with dataclasses.replace(config.sac, alpha=..., "
    "seed=seed) on CellCoverage(ablation_env(config)), then fly one deterministic episode on a "
    "fresh ablation_env(config) reset with seed=seed; success = its last info['success']",
    "coverage": "coverage = len(wrapper.cells) of the training env / the world's free cells",
    "action_spread": "action_spread = the std of config.samples stochastic actions "
    "(predict(..., deterministic=False)) at each state of the evaluation flight, averaged over "
    "states and action dimensions",
    "action_jerk": "action_jerk = metrics.smoothness of the evaluation flight's (T, 2) actions",
    "final_alpha": "final_alpha = agent.alpha after training",
}
TOLERANCES = {
    "success": 1e-6,
    "coverage": 1e-6,
    "action_spread": 0.15,
    "action_jerk": 1e-4,
    "final_alpha": 1e-4,
}


def check_entropy_ablation(fn: Callable, *, seed: int = 0) -> int:
    """Run ``fn(EntropyAblationConfig.for_mode())``, re-measure ``alpha_0.2`` on the first seed
    (shifted by ``seed``), print the table and check the facts that hold on every seed."""
    name = "entropy_ablation"
    base = EntropyAblationConfig.for_mode()
    config = dataclasses.replace(base, seeds=tuple(s + seed for s in base.seeds))
    runs = _structure(fn(config), config)
    firsts = [tuple(runs[v][0].values()) for v in ALPHAS]
    if len(set(firsts)) < len(firsts):
        raise ExerciseFailed(
            f"{name}: two variants gave exactly the same numbers: build a new SAC per "
            "variant with dataclasses.replace(config.sac, alpha=ALPHAS[name], seed=seed)"
        )
    want = measure_entropy_run(ALPHAS["alpha_0.2"], config.seeds[0], config)
    got = runs["alpha_0.2"][0]
    for metric, rtol in TOLERANCES.items():
        if not math.isclose(got[metric], want[metric], rel_tol=rtol, abs_tol=1e-6):
            raise ExerciseFailed(
                f"{name}: result['alpha_0.2'][0][{metric!r}] = {got[metric]:.6g} but re-running "
                f"that variant with seed {config.seeds[0]} gives {want[metric]:.6g}; "
                f"{HINTS[metric]}"
            )
    print(entropy_table(runs))
    for k, s in enumerate(config.seeds):
        narrow, wide = runs["alpha_0"][k]["action_spread"], runs["alpha_0.2"][k]["action_spread"]
        if not narrow < wide:
            raise ExerciseFailed(
                f"{name}: with seed {s}, α = 0 has an action spread {narrow:.3g} >= α = 0.2's "
                f"{wide:.3g}; without the entropy bonus the policy narrows: is alpha_0 really "
                "trained with alpha=0.0?"
            )
        final = runs["alpha_auto"][k]["final_alpha"]
        if not final < config.sac.initial_alpha:
            raise ExerciseFailed(
                f"{name}: with seed {s}, the automatic α ended at {final:.3g}, not below its "
                f"initial {config.sac.initial_alpha}: read it from agent.alpha after learn"
            )
    return len(ALPHAS) * len(config.seeds)
