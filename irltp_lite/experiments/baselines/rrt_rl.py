"""RRT-RL (the paper's [19], Table 1): RRT* waypoints flown by a learnt local controller.

A global planner gives a waypoint polyline; an RL policy flies the point-mass UAV from each
waypoint to the next. Our version:

* **global**: `planners.rrt_star` on the evaluation scenario (``rrt_iterations`` samples; if it
  finds no path, the only waypoint is the goal, so the local policy is on its own);
* **local**: our SAC trained on the hand-made reward *of the hop*, not of the whole task:
  `HopObservation` replaces the goal vector of the observation by the vector to the current
  waypoint (÷ ``2·size``, clipped to [-1, 1]), gives the progress towards that waypoint as the
  reward's progress term plus ``hop_bonus`` when it is reached (within ``switch_radius``), and
  then switches to the next one. The policy therefore only ever learns short hops (≤ one move,
  ~10 m), a skill that does not depend on which planner made the chain.
* **training hops** come from unit-cost A* cell paths of the training scenarios (milliseconds;
  RRT* costs ~1 s a scenario here), whose hops have the same length as RRT*'s (its steering
  step is one move). Episodes, success and the *task* return (hand-made reward of the whole
  flight) are logged as for every learner.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from irltp_lite import planning as planners
from irltp_lite.envs.rewards import HandMadeReward
from irltp_lite.errors import NoPathError
from irltp_lite.experiments.baselines.base import TrainedMethod, TrainLog, TrainSetup, train_env
from irltp_lite.experiments.baselines.heuristic import rrt_star_planner
from irltp_lite.experiments.baselines.rl_methods import GOAL_RADIUS, sac_config
from irltp_lite.experiments.evaluate import EvalConfig, PolicyMethod, scenario_env
from irltp_lite.geo.world import HexWorld, Scenario

Planner = Callable[[HexWorld, np.ndarray, np.ndarray], np.ndarray]


def astar_planner(world: HexWorld, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Unit-cost A* cell centres ``(K, 3)`` (the training hops)."""
    return planners.astar(world, start, goal).points


class HopObservation(gym.Wrapper):
    """Fly a waypoint chain hop by hop: observation, reward and waypoint switching.

    Args:
        env: a `HexNav3DEnv` (or a wrapper of one: the episode recorder stays inside, so it
            logs the task's own reward).
        planner: ``planner(world, start, goal) -> (K, 3)`` waypoints, start first, goal last.
        switch_radius: distance (m) at which a waypoint counts as reached (default size / 2).
        hop_bonus: reward for reaching an intermediate waypoint.
        reward: the hand-made reward, applied with the hop's progress.
    """

    def __init__(
        self,
        env: gym.Env,
        planner: Planner,
        *,
        switch_radius: float | None = None,
        hop_bonus: float = 1.0,
        reward: HandMadeReward | None = None,
    ):
        super().__init__(env)
        base = env.unwrapped
        self.size = float(base.layout.size)
        self.planner = planner
        self.switch_radius = 0.5 * self.size if switch_radius is None else float(switch_radius)
        self.hop_bonus = float(hop_bonus)
        self.reward_fn = reward or HandMadeReward(scale=self.size)
        self.observation_space = spaces.Box(
            env.observation_space.low, env.observation_space.high, dtype=np.float32
        )
        self.waypoints = np.zeros((1, 3))
        self.k = 0
        self._cache: dict[tuple, np.ndarray] = {}

    def _plan(self, scenario: Scenario) -> np.ndarray:
        key = (
            id(self.planner),
            scenario.world.occupancy.tobytes(),
            tuple(scenario.start.tolist()),
            tuple(scenario.goal.tolist()),
        )
        if key not in self._cache:
            goal = scenario.world.layout.cell_to_point(scenario.goal)[None]
            try:
                points = np.asarray(self.planner(scenario.world, scenario.start, scenario.goal))
            except NoPathError:
                points = goal
            self._cache[key] = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        return self._cache[key]

    def _hop_obs(self, obs: np.ndarray, position: np.ndarray) -> np.ndarray:
        obs = np.array(obs, dtype=np.float32)
        vec = (self.waypoints[self.k] - position) / (2.0 * self.size)
        obs[:3] = np.clip(vec, -1.0, 1.0)
        return obs

    def _advance(self, position: np.ndarray) -> bool:
        """Switch past every reached intermediate waypoint; True if one was reached."""
        reached = False
        last = len(self.waypoints) - 1
        while (
            self.k < last
            and np.linalg.norm(self.waypoints[self.k] - position) <= self.switch_radius
        ):
            self.k += 1
            reached = True
        return reached

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.waypoints = self._plan(self.env.unwrapped.scenario)
        self.k = 0
        position = np.asarray(info["sensed_position"], dtype=np.float64)
        self._advance(position)  # the first waypoint is the start
        self._dist = float(np.linalg.norm(self.waypoints[self.k] - position))
        info["waypoints"] = self.waypoints
        return self._hop_obs(obs, position), info

    def step(self, action):
        obs, _, terminated, truncated, info = self.env.step(action)
        position = np.asarray(info["sensed_position"], dtype=np.float64)
        dist = float(np.linalg.norm(self.waypoints[self.k] - position))
        hop = dict(info, progress=self._dist - dist)
        reward = self.reward_fn(obs, action, obs, hop)  # the hop's hand-made reward
        if self._advance(position):
            reward += self.hop_bonus
            dist = float(np.linalg.norm(self.waypoints[self.k] - position))
        self._dist = dist
        info["hop"] = self.k
        return self._hop_obs(obs, position), float(reward), terminated, truncated, info


def train_rrt_rl(
    setup: TrainSetup,
    demos: Sequence | None = None,
    *,
    progress: bool = False,
    rrt_iterations: int = 500,
) -> TrainedMethod:
    """Train the hop controller (SAC, ``setup.env_steps`` steps on A* hops of the training
    scenarios); the method plans RRT* (``rrt_iterations`` samples) on each evaluation scenario
    and flies its waypoints with it. The demonstrations are not used."""
    from irltp_lite.rl import SAC

    t0, log = time.perf_counter(), TrainLog()
    env = HopObservation(train_env(setup, log, goal_radius=GOAL_RADIUS), astar_planner)
    agent = SAC(env, sac_config(setup))
    agent.learn(setup.env_steps, progress=progress)
    global_planner = rrt_star_planner(rrt_iterations)

    def make_env(scenario: Scenario, cfg: EvalConfig) -> gym.Env:
        return HopObservation(scenario_env(scenario, cfg), global_planner)

    method = PolicyMethod("rrt_rl", agent.predict, family="rl", make_env=make_env)
    log.seconds = time.perf_counter() - t0
    return TrainedMethod(method, log, agent.predict)
