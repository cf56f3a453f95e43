"""The hand-made default reward of the navigation environments, for the RL baselines.

The IRL-TP paper (§4, Table 2) trains DQN, PPO and SAC baselines on "a manually designed reward
function" balancing goal reaching, collision avoidance and efficiency without giving it; this is
our documented stand-in. IRL methods replace it by a learned ``r_θ`` (Eq. 3) passed as the
environment's ``reward`` callable.

Every reward callable has the signature ``reward(obs, action, next_obs, info) -> float``, where
``info`` is the dictionary the environment's ``step`` returns (keys ``progress``, ``success``,
``collision``, ``clearance``, …; see the environments' docstrings).

`CorridorProgressReward` is the reward every RL baseline trains on (one fair setting): progress
along its own corridor, the quantity r_θ sees, with the same success and collision terms.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import gymnasium as gym
import numpy as np


class RewardFn(Protocol):
    """A reward callable: ``reward(obs, action, next_obs, info) -> float``."""

    def __call__(
        self, obs: np.ndarray, action: Any, next_obs: np.ndarray, info: dict[str, Any]
    ) -> float: ...


@dataclass(frozen=True)
class HandMadeReward:
    """Progress toward the goal, a time cost, terminal bonus/penalty and a proximity penalty::

        r = progress_weight · progress / scale − step_cost
            + goal_bonus · [success] − collision_penalty · [collision]
            − proximity_weight · max(0, 1 − clearance / safe_distance)

    ``progress = d_{t} − d_{t+1}`` is the decrease of the Euclidean distance to the goal (m) in
    this step, so the progress terms of an episode sum to ``(d_0 − d_T) / scale`` whatever the
    path (a potential-based shaping term); ``scale`` is the hex circumradius (5 m by default).

    Attributes:
        progress_weight: reward per ``scale`` metres of distance to the goal closed.
        step_cost: cost paid every step (prefers short flights).
        goal_bonus: added once when the goal is reached.
        collision_penalty: subtracted once on a collision (or an invalid discrete move).
        proximity_weight: largest per-step penalty for flying close to an obstacle.
        safe_distance: clearance (m) below which the proximity penalty starts.
        scale: metres per unit of progress; ``None`` reads ``info["scale"]`` (the env's hex size).
    """

    progress_weight: float = 1.0
    step_cost: float = 0.01
    goal_bonus: float = 10.0
    collision_penalty: float = 10.0
    proximity_weight: float = 0.1
    safe_distance: float = 1.0
    scale: float | None = None

    def __call__(
        self, obs: np.ndarray, action: Any, next_obs: np.ndarray, info: dict[str, Any]
    ) -> float:
        scale = info.get("scale", 1.0) if self.scale is None else self.scale
        reward = self.progress_weight * info["progress"] / scale - self.step_cost
        if info["success"]:
            reward += self.goal_bonus
        if info["collision"]:
            reward -= self.collision_penalty
        gap = 1.0 - info["clearance"] / self.safe_distance
        if gap > 0.0:
            reward -= self.proximity_weight * gap
        return float(reward)


default_reward = HandMadeReward()
"""The default reward of every environment (`HandMadeReward` with its default weights)."""


@dataclass(frozen=True)
class CorridorRewardWeights:
    """Weights of `CorridorProgressReward` (the `HandMadeReward` defaults for the shared terms).

    Attributes:
        progress_weight: reward per hex circumradius of corridor arc length gained.
        step_cost: cost paid every step.
        goal_bonus: added once when the goal is reached.
        collision_penalty: subtracted once on a collision (or an invalid discrete move).
    """

    progress_weight: float = 1.0
    step_cost: float = 0.01
    goal_bonus: float = 10.0
    collision_penalty: float = 10.0


class CorridorProgressReward(gym.Wrapper):
    """The one hand-made reward of every RL learner: progress along the episode's corridor (the
    quantity the IRL-TP reward r_θ sees) plus success and collision terms::

        r = progress_weight · (s_{t+1} − s_t) / size − step_cost
            + goal_bonus · [success] − collision_penalty · [collision]

    ``s_t`` is the arc length (m) of the UAV's projection on the corridor centre line
    (`irl.corridor.Corridor.project`) and ``size`` the hex circumradius, so the progress terms
    of an episode sum to ``(s_T − s_0) / size`` whatever the flight: potential-based shaping.

    Wraps a `CorridorObservation` (or a wrapper of one, whose ``corridor`` attribute is the
    episode's corridor); ``info["task_reward"]`` (the env's own reward, what training curves
    log) is left as it is.
    """

    def __init__(self, env: gym.Env, weights: CorridorRewardWeights = CorridorRewardWeights()):
        super().__init__(env)
        self.weights = weights
        self._arc = 0.0

    def _arc_of(self, info: dict[str, Any]) -> float:
        return self.env.get_wrapper_attr("corridor").project(np.asarray(info["position"]))[1]

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._arc = self._arc_of(info)
        return obs, info

    def step(self, action):
        obs, _, terminated, truncated, info = self.env.step(action)
        arc = self._arc_of(info)
        w = self.weights
        reward = (
            w.progress_weight * (arc - self._arc) / self.env.unwrapped.layout.size - w.step_cost
        )
        reward += w.goal_bonus * bool(info["success"]) - w.collision_penalty * bool(
            info["collision"]
        )
        self._arc = arc
        return obs, float(reward), terminated, truncated, info
