"""Pursuit rows: a proportional controller with no learning that flies a corridor (the protocol, docs/architecture.md).

Beside every learned method stands the controller that could beat it: it reads the corridor
observation (`irl.corridor.CorridorObservation`) and steers at its look-ahead point,

    v_des = min(cruise, sqrt(2 · brake_margin · max_accel · remaining)) · unit(l)
    a     = k_v (v_des − v) + drag · v,           action = clip(a / max_accel, −1, 1)

with ``l`` the vector to the look-ahead point and ``v`` the velocity, both read from the
observation, and ``remaining`` the corridor length left (the observation's
``corridor_remaining`` times the world's diagonal). If a row of learning does not beat this one
on the same corridor, the corridor, not the learning, explains its score.

Three rows differ only in the corridor they fly: ``pursuit_shortest`` (unit-cost A*),
``pursuit_learned`` (IRL-TP's own corridor, planned on its learned reward) and
``pursuit_expert`` (the expert's planner: an oracle, labelled so).

Residual actions (IRL-TP's ``action="residual"`` variant): a learned policy outputs
``r ∈ [-1, 1]³`` and the env receives ``clip(pursuit(obs) + RESIDUAL_SCALE · r, -1, 1)``
(`ResidualPursuit` for training, `ResidualPolicyMethod` for the harness, `residual_of` turns a
demonstration's commands into the residuals a clone learns). With ``RESIDUAL_SCALE = 2`` every
command in [-1, 1]³ is reachable from any controller command, so the expert's flights replay
exactly; at ``r = 0`` the policy is the ``pursuit_learned`` row.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from irltp_lite.experiments.baselines.base import TrainedMethod, TrainLog, TrainSetup
from irltp_lite.experiments.evaluate import EvalConfig, rollout, scenario_env, scenario_seed
from irltp_lite.experiments.metrics import Episode
from irltp_lite.geo.uav import TrackingGains, UAVParams
from irltp_lite.geo.world import Scenario
from irltp_lite.irl.corridor import CorridorObservation

VELOCITY = slice(3, 6)
"""Observation slots of the velocity / max_speed (`envs.hexnav3d.OBSERVATION_NAMES`)."""
RESIDUAL_SCALE = 2.0
"""Command units of a residual action of 1 (module docstring)."""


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


def observed_pursuit(
    env: gym.Env, obs: np.ndarray, gains: PursuitGains = PursuitGains()
) -> np.ndarray:
    """`pursuit_action` from an observation of ``env`` (a `CorridorObservation` or a wrapper
    of one) in its current scenario: the look-ahead vector and remaining length are the
    corridor features (always the observation's last 5), the velocity its `VELOCITY` slots."""
    params = env.unwrapped.params
    diag = env.get_wrapper_attr("diagonal")  # the world's, set at reset
    reach = env.get_wrapper_attr("lookahead") + env.get_wrapper_attr("size")
    velocity = np.asarray(obs[VELOCITY], dtype=np.float64) * params.max_speed
    lookahead = np.asarray(obs[-5:-2], dtype=np.float64) * reach
    return pursuit_action(lookahead, velocity, float(obs[-1]) * diag, params, gains)


def residual_command(base_command: np.ndarray, residual: np.ndarray) -> np.ndarray:
    """``clip(base + RESIDUAL_SCALE · clip(residual, -1, 1), -1, 1)`` ``(3,)``."""
    r = np.clip(np.asarray(residual, dtype=np.float64).reshape(3), -1.0, 1.0)
    return np.clip(base_command + RESIDUAL_SCALE * r, -1.0, 1.0)


def residual_of(base_commands: np.ndarray, commands: np.ndarray) -> np.ndarray:
    """The residuals ``(N, 3)`` float32 that give ``commands`` ``(N, 3)`` (in [-1, 1]) on top
    of ``base_commands``: ``(commands − base) / RESIDUAL_SCALE`` (exact inverse of
    `residual_command`)."""
    diff = np.asarray(commands, dtype=np.float64) - np.asarray(base_commands, dtype=np.float64)
    return np.clip(diff / RESIDUAL_SCALE, -1.0, 1.0).astype(np.float32)


class ResidualPursuit(gym.Wrapper):
    """Actions are residuals on the pursuit controller's command (module docstring).

    ``env`` is a `CorridorObservation` (or a wrapper of one); its ``observation_names`` and
    corridor attributes are passed on. ``info["command"]`` is the command sent.
    """

    def __init__(self, env: gym.Env, gains: PursuitGains = PursuitGains()):
        super().__init__(env)
        self.gains = gains
        self.observation_names = env.get_wrapper_attr("observation_names")
        self.action_space = gym.spaces.Box(-1.0, 1.0, (3,), dtype=np.float32)
        self._obs: np.ndarray | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self._obs = obs
        return obs, info

    def base_command(self, obs: np.ndarray) -> np.ndarray:
        """The controller's command ``(3,)`` at observation ``obs`` of the current episode."""
        return observed_pursuit(self.env, obs, self.gains)

    def step(self, action):
        command = residual_command(self.base_command(self._obs), action)
        obs, reward, terminated, truncated, info = self.env.step(command.astype(np.float32))
        self._obs = obs
        info["command"] = command
        return obs, reward, terminated, truncated, info


@dataclass
class ResidualPolicyMethod:
    """A residual policy ``act(obs) -> r`` flown on the pursuit controller's command.

    Attributes:
        name: the row's name.
        act: the learned residual policy.
        make_env: ``make_env(scenario, cfg)`` of its corridor-wrapped env.
        family: the row's family.
        gains: the controller's gains (those of its training).
    """

    name: str
    act: Callable[[np.ndarray], np.ndarray]
    make_env: Callable[[Scenario, EvalConfig], gym.Env]
    family: str = "irl"
    gains: PursuitGains = field(default_factory=PursuitGains)

    def episode(self, scenario: Scenario, cfg: EvalConfig) -> Episode:
        env = self.make_env(scenario, cfg)

        def command(obs: np.ndarray) -> np.ndarray:
            return residual_command(observed_pursuit(env, obs, self.gains), self.act(obs))

        return rollout(env, command, cfg, seed=scenario_seed(scenario))


def source_env(scenario: Scenario, cfg: EvalConfig, source: str) -> gym.Env:
    """`evaluate.scenario_env` in a `CorridorObservation` of a planner-free ``source``
    (``"shortest"`` or ``"expert"``)."""

    return CorridorObservation(scenario_env(scenario, cfg), source=source)


@dataclass
class PursuitMethod:
    """The pursuit controller flying a corridor on every scenario.

    Attributes:
        name: the row's name.
        source: corridor source (`irl.corridor.CORRIDOR_SOURCES`).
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
        # the scenario's own disturbance seed, as every learned row's (`PolicyMethod`)
        return rollout(
            env,
            lambda obs: observed_pursuit(env, obs, self.gains),
            cfg,
            seed=scenario_seed(scenario),
        )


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
