"""IRL-TP (paper §3.4, Algorithm 1) trained on the shared setup and wrapped for the harness.

The policy flies `HexNav3D-v0` with the corridor observation (`envs.corridor`), in training and
in evaluation. The training env's own reward stays the hand-made default, so the
`baselines.base.EpisodeRecorder` logs the task return like every other learner's, while SAC
learns from the reward network r_θ (`irl.irltp.IRLTP.sac_reward`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence

import gymnasium as gym

from irltp_lite.baselines.base import TrainedMethod, TrainLog, TrainSetup, train_env
from irltp_lite.envs.corridor import CorridorObservation
from irltp_lite.evaluate import EvalConfig, PolicyMethod, evaluate, scenario_env
from irltp_lite.experts import Demonstration
from irltp_lite.irl.irltp import IRLTP, IRLTPConfig
from irltp_lite.transitions import Transitions, demo_env, expert_transitions
from irltp_lite.world import Scenario, make_scenario

GOAL_RADIUS = 1.0
"""Success radius (m) of training and of the expert replay: the experts' own
`ExpertConfig.goal_radius`, so the whole demonstrated flight is imitated (stricter than the
harness's 2.5 m, which only decides success at evaluation)."""

__all__ = ["GOAL_RADIUS", "IRLTPConfig", "corridor_policy_env", "irltp_expert", "train_irltp"]


def corridor_policy_env(scenario: Scenario, cfg: EvalConfig) -> gym.Env:
    """`evaluate.scenario_env` wrapped in `CorridorObservation` (the policy's observation)."""
    return CorridorObservation(scenario_env(scenario, cfg))


def irltp_expert(demos: Sequence[Demonstration]) -> Transitions:
    """The successful demonstrations replayed in the corridor-wrapped env (for μ_E, Eq. 6)."""
    return expert_transitions(
        demos, lambda d: CorridorObservation(demo_env(d, goal_radius=GOAL_RADIUS))
    )


def training_validation(setup: TrainSetup, n: int) -> Callable[[Callable], float] | None:
    """``validate(predict) -> score`` on the first ``n`` *training* scenarios (None for n = 0):
    success rate minus a tenth of the collision rate, flown by the harness."""
    if n <= 0:
        return None
    cfg = EvalConfig(shape=setup.shape, density=setup.density, episodes=n, seed=setup.seed)
    scenarios = [make_scenario(setup.shape, setup.density, int(s)) for s in setup.train_seeds()[:n]]

    def validate(predict: Callable) -> float:
        method = PolicyMethod("irltp", predict, family="irl", make_env=corridor_policy_env)
        _, s = evaluate(method, cfg, scenarios=scenarios)
        return s["success_rate"] - 0.001 * s["collisions_per_100"]

    return validate


def setup_config(setup: TrainSetup, config: IRLTPConfig) -> IRLTPConfig:
    """``config`` with the setup's SAC sizes and seed, and the outer iterations capped so that
    ``outer_iterations × K <= setup.env_steps`` (every learner gets the same env steps)."""
    budget = max(1, math.floor(setup.env_steps / config.steps_per_iteration))
    return dataclasses.replace(
        config,
        hidden_sizes=tuple(setup.hidden_sizes),
        batch_size=setup.batch_size,
        seed=setup.seed,
        outer_iterations=min(config.outer_iterations, budget),
    )


def train_irltp(
    setup: TrainSetup,
    demos: Sequence[Demonstration],
    config: IRLTPConfig = IRLTPConfig(),
    *,
    progress: bool = True,
) -> TrainedMethod:
    """Train IRL-TP on the setup's scenarios from the expert ``demos`` (of the same scenarios).

    Returns:
        A `TrainedMethod` whose method is ``PolicyMethod("irltp", family="irl")`` flying the
        corridor-wrapped env; ``method.trainer`` is the `IRLTP` (reward network, history).

    Raises:
        InvalidInputError: no successful demonstration.
        DivergenceError: a non-finite reward, loss or feature gap.
    """
    t0, log = time.perf_counter(), TrainLog()
    config = setup_config(setup, config)
    expert = irltp_expert(demos)
    env = CorridorObservation(train_env(setup, log, goal_radius=GOAL_RADIUS))
    logger = setup.logger("irltp")
    try:
        trainer = IRLTP(env, expert, config, goal_radius=GOAL_RADIUS).train(
            progress=progress,
            validate=training_validation(setup, config.validation_scenarios),
            logger=logger,
        )
    finally:
        if logger is not None:
            logger.close()
    log.seconds = time.perf_counter() - t0
    if trainer.selected_iteration is not None:  # the episodes of the iterations before the kept
        log.kept_episodes = sum(
            h["episodes"] for h in trainer.history[: trainer.selected_iteration]
        )
    method = PolicyMethod("irltp", trainer.predict, family="irl", make_env=corridor_policy_env)
    method.trainer = trainer
    return TrainedMethod(method, log, trainer.agent.predict)
