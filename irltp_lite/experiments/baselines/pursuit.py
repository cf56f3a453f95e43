"""Pursuit rows: a proportional controller with no learning that flies a corridor (the protocol, docs/architecture.md).

Beside every learned method stands the controller that could beat it: it reads the corridor
observation (`envs.corridor.CorridorObservation`) and steers at its look-ahead point,

    v_des = min(cruise, sqrt(2 · brake_margin · max_accel · remaining)) · unit(l)
    a     = k_v (v_des − v) + drag · v,           action = clip(a / max_accel, −1, 1)

with ``l`` the vector to the look-ahead point and ``v`` the velocity, both read from the
observation, and ``remaining`` the corridor length left (the observation's
``corridor_remaining`` times the world's diagonal). If a row of learning does not beat this one
on the same corridor, the corridor, not the learning, explains its score.

Three rows differ only in the corridor they fly: ``pursuit_shortest`` (unit-cost A*),
``pursuit_learned`` (IRL-TP's own corridor, planned on its learned reward) and
``pursuit_expert`` (the expert's planner: an oracle, labelled so).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from irltp_lite.experiments.baselines.base import TrainedMethod, TrainLog, TrainSetup
from irltp_lite.experiments.evaluate import EvalConfig, rollout, scenario_env
from irltp_lite.experiments.metrics import Episode
from irltp_lite.geo.uav import TrackingGains, UAVParams
from irltp_lite.geo.world import Scenario

VELOCITY = slice(3, 6)
"""Observation slots of the velocity / max_speed (`envs.hexnav3d.OBSERVATION_NAMES`)."""


@dataclass(frozen=True)
class PursuitGains:
    """Gains of the pursuit controller (the experts' `uav.TrackingGains` defaults).

    Attributes:
        cruise_speed: desired speed far from the goal (m/s).
        k_v: velocity-error gain (1/s).
        brake_margin: fraction of ``max_accel`` budgeted for braking into the goal.
    """

    cruise_speed: float = TrackingGains().cruise_speed
    k_v: float = TrackingGains().k_v
    brake_margin: float = TrackingGains().brake_margin


def pursuit_action(
    lookahead_vector: np.ndarray,
    velocity: np.ndarray,
    remaining: float,
    params: UAVParams,
    gains: PursuitGains = PursuitGains(),
) -> np.ndarray:
    """One command of the controller (module docstring) ``(3,)`` in [-1, 1].

    Args:
        lookahead_vector: ``(3,)`` metres from the UAV to the corridor's look-ahead point.
        velocity: ``(3,)`` m/s.
        remaining: corridor length left (m).
    """
    dist = float(np.linalg.norm(lookahead_vector))
    speed = min(
        gains.cruise_speed,
        params.max_speed,
        math.sqrt(2.0 * gains.brake_margin * params.max_accel * max(remaining, 0.0)),
    )
    v_des = speed * lookahead_vector / dist if dist > 1e-9 else np.zeros(3)
    accel = gains.k_v * (v_des - velocity) + params.drag * velocity
    return np.clip(accel / params.max_accel, -1.0, 1.0)


def source_env(scenario: Scenario, cfg: EvalConfig, source: str) -> gym.Env:
    """`evaluate.scenario_env` in a `CorridorObservation` of a planner-free ``source``
    (``"shortest"`` or ``"expert"``)."""
    from irltp_lite.irl.corridor import CorridorObservation

    return CorridorObservation(scenario_env(scenario, cfg), source=source)


@dataclass
class PursuitMethod:
    """The pursuit controller flying a corridor on every scenario.

    Attributes:
        name: the row's name.
        source: corridor source (`envs.corridor.CORRIDOR_SOURCES`).
        make_env: ``make_env(scenario, cfg)`` of the corridor-wrapped env to fly; default
            `source_env` of ``source`` (a learned corridor brings its method's own).
        gains: controller gains.
    """

    name: str
    source: str
    make_env: Callable[[Scenario, EvalConfig], gym.Env] | None = None
    gains: PursuitGains = field(default_factory=PursuitGains)
    family: str = "pursuit"

    def episode(self, scenario: Scenario, cfg: EvalConfig) -> Episode:
        if self.make_env is None:
            env = source_env(scenario, cfg, self.source)
        else:
            env = self.make_env(scenario, cfg)
        low, high = scenario.world.bounds
        diag = float(np.linalg.norm(high - low))
        reach = env.lookahead + env.size  # the look-ahead vector's normalisation

        def act(obs: np.ndarray) -> np.ndarray:
            velocity = np.asarray(obs[VELOCITY], dtype=np.float64) * cfg.params.max_speed
            lookahead = np.asarray(obs[-5:-2], dtype=np.float64) * reach
            return pursuit_action(
                lookahead, velocity, float(obs[-1]) * diag, cfg.params, self.gains
            )

        return rollout(env, act, cfg)


def train_pursuit(
    setup: TrainSetup, demos: Sequence | None = None, *, progress: bool = False, source: str
) -> TrainedMethod:
    """The pursuit row on a planner-free corridor ``source`` (nothing to learn: an empty log)."""
    method = PursuitMethod(f"pursuit_{source}", source)
    return TrainedMethod(method, TrainLog(), None, corridor_source=source)


def train_pursuit_shortest(setup, demos=None, *, progress=False) -> TrainedMethod:
    """``pursuit_shortest``: the controller on the unit-cost A* corridor."""
    return train_pursuit(setup, demos, source="shortest")


def train_pursuit_expert(setup, demos=None, *, progress=False) -> TrainedMethod:
    """``pursuit_expert`` (oracle): the controller on the expert planner's corridor."""
    return train_pursuit(setup, demos, source="expert")


def train_pursuit_learned(setup, demos, *, progress=False, config=None) -> TrainedMethod:
    """``pursuit_learned``: the controller on IRL-TP's own corridor, planned on the cell reward
    IRL-TP fits from ``demos`` (`baselines.irltp_method.policy_corridor` with the setup's seed and
    ``config``, default `IRLTPConfig()`: the corridor of the ``irltp`` row). Fitting that reward
    takes no env step; the row learns no policy (an empty log)."""
    from irltp_lite.experiments.baselines.irltp_method import (
        IRLTPConfig,
        policy_corridor,
        setup_config,
    )

    t0 = time.perf_counter()
    corridor = policy_corridor(demos, setup_config(setup, config or IRLTPConfig()))
    method = PursuitMethod("pursuit_learned", corridor.source, make_env=corridor.policy_env)
    log = TrainLog(seconds=time.perf_counter() - t0)
    return TrainedMethod(method, log, None, corridor_source=corridor.source)
