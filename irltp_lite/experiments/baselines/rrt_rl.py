"""RRT-RL (the paper's [19], Table 1): RRT* waypoints flown by a learnt local controller.

A global planner gives a waypoint polyline; an RL policy flies the point-mass UAV from each
waypoint to the next. Our version:

* **global**: `planners.rrt_star` on the evaluation scenario (``rrt_iterations`` samples; if it
  finds no path, the only waypoint is the goal, so the local policy is on its own);
* **local**: our SAC trained on the hand-made reward *of the hop*, not of the whole task:
  `HopObservation` gives the controller what a hop needs and nothing else — the vector to the
  current waypoint (÷ ``2·size``, clipped to [-1, 1]) and its velocity (÷ ``max_speed``) —
  rewards the progress towards that waypoint (the hand-made reward's progress term) plus
  ``hop_bonus`` when it is reached (within ``switch_radius``), and then switches to the next
  one. The policy therefore only ever learns short hops (≤ one move, ~10 m), a skill that does
  not depend on which planner made the chain;
* **control period**: the controller decides every `CONTROL_PERIOD` env steps (0.5 s) and its
  acceleration command is held in between (`ActionRepeat` in training, `HeldAction` in flight);
* **symmetry**: the hop's dynamics (isotropic drag, a speed ball, the action box) and reward do
  not change when the axes are permuted or flipped, so `HopSymmetry` stores every flown
  decision again under ``symmetry_copies`` random signed permutations of the axes. Without
  these two, the learner (ours and stable-baselines3's alike) reached 0–18 % of one
  free-space hop at 3,000–10,000 steps, with them 98–100 % at 3,000 (docs/rrt-rl.md);
* **training hops** come from unit-cost A* cell paths of the training scenarios (milliseconds;
  RRT* costs ~1 s a scenario here), whose hops have the same length as RRT*'s (its steering
  step is one move). Episodes, success and the *task* return (hand-made reward of the whole
  flight) are logged as for every learner.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from irltp_lite import planning as planners
from irltp_lite.envs.rewards import HandMadeReward
from irltp_lite.errors import InvalidInputError, NoPathError
from irltp_lite.experiments.baselines.base import TrainedMethod, TrainLog, TrainSetup, train_env
from irltp_lite.experiments.baselines.heuristic import rrt_star_planner
from irltp_lite.experiments.baselines.rl_methods import GOAL_RADIUS, sac_config
from irltp_lite.experiments.evaluate import (
    EvalConfig,
    rollout,
    scenario_env,
    scenario_seed,
)
from irltp_lite.experiments.metrics import Episode
from irltp_lite.geo.world import HexWorld, Scenario
from irltp_lite.rl import SAC

Planner = Callable[[HexWorld, np.ndarray, np.ndarray], np.ndarray]


def astar_planner(world: HexWorld, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Unit-cost A* cell centres ``(K, 3)`` (the training hops)."""
    return planners.astar(world, start, goal).points


HOP_INPUTS = ("goal_x", "goal_y", "goal_z", "vel_x", "vel_y", "vel_z")
"""The env observation entries a hop controller keeps (`envs.hexnav3d.OBSERVATION_NAMES`); the
goal vector becomes the vector to the current waypoint."""

SYMMETRY_COPIES = 4
"""Signed-permutation copies `HopSymmetry` stores per flown step in `train_rrt_rl`."""

CONTROL_PERIOD = 5
"""Env steps (of 0.1 s) each hop-controller action is held for: it decides at 2 Hz. At 10 Hz one
action changes the velocity by at most 0.4 m/s, so its effect on the value (its advantage) is
too small for the critic to resolve in a few thousand steps (docs/rrt-rl.md)."""


class HopObservation(gym.Wrapper):
    """Fly a waypoint chain hop by hop: observation, reward and waypoint switching.

    The observation is ``(waypoint − p) / (2·size)`` (clipped to [-1, 1]) then ``v / max_speed``
    (`HOP_INPUTS`): a hop is a straight collision-free segment of the global plan, so the
    controller is given the hop and its own motion, not the world's rays or the task's goal.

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
        names = tuple(getattr(base, "observation_names", ()))
        if names[:6] != HOP_INPUTS:
            raise InvalidInputError(
                f"HopObservation needs an env whose observation starts with {HOP_INPUTS}, "
                f"got {names[:6]}"
            )
        self.observation_space = spaces.Box(-1.0, 1.0, (len(HOP_INPUTS),), dtype=np.float32)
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
        out = np.array(obs[: len(HOP_INPUTS)], dtype=np.float32)  # the velocity stays
        vec = (self.waypoints[self.k] - position) / (2.0 * self.size)
        out[:3] = np.clip(vec, -1.0, 1.0)
        return out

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


class ActionRepeat(gym.Wrapper):
    """Training only: each action is applied for ``period`` env steps (fewer if the episode
    ends first); the rewards of those steps are summed. Every env step still reaches the inner
    env (and its episode recorder)."""

    def __init__(self, env: gym.Env, period: int = CONTROL_PERIOD):
        super().__init__(env)
        if int(period) < 1:
            raise InvalidInputError(f"ActionRepeat period must be >= 1, got {period}")
        self.period = int(period)

    def step(self, action):
        total = 0.0
        for _ in range(self.period):
            obs, reward, terminated, truncated, info = self.env.step(action)
            total += float(reward)
            if terminated or truncated:
                break
        return obs, total, terminated, truncated, info


class HeldAction:
    """``act(obs)`` that calls ``predict`` every ``period``-th call and repeats its action in
    between: the `ActionRepeat` control period, flown step by step (so every env step is
    recorded). Use a fresh one per episode."""

    def __init__(self, predict: Callable[[np.ndarray], np.ndarray], period: int = CONTROL_PERIOD):
        if int(period) < 1:
            raise InvalidInputError(f"HeldAction period must be >= 1, got {period}")
        self.predict, self.period = predict, int(period)
        self._calls, self._action = 0, None

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        if self._calls % self.period == 0:
            self._action = self.predict(obs)
        self._calls += 1
        return self._action


@dataclass
class HopControllerMethod:
    """RRT-RL as the harness sees it: ``make_env`` (RRT* waypoints, `HopObservation`) flown by
    ``predict`` at its control period (`HeldAction`, a fresh one per episode)."""

    name: str
    predict: Callable[[np.ndarray], np.ndarray]
    make_env: Callable[[Scenario, EvalConfig], gym.Env]
    period: int = CONTROL_PERIOD
    family: str = "rl"

    def episode(self, scenario: Scenario, cfg: EvalConfig) -> Episode:
        env = self.make_env(scenario, cfg)
        act = HeldAction(self.predict, self.period)
        return rollout(env, act, cfg, seed=scenario_seed(scenario))


AXIS_SYMMETRIES = np.array(
    [
        np.diag(signs) @ np.eye(3)[list(order)]
        for order in itertools.permutations(range(3))
        for signs in itertools.product((-1.0, 1.0), repeat=3)
    ],
    dtype=np.float32,
)
"""The 48 signed permutation matrices ``(48, 3, 3)``: the rotations and reflections that map the
action box [-1, 1]³ onto itself."""


def transform_hop(matrices: np.ndarray, obs: np.ndarray, action: np.ndarray):
    """Apply ``matrices`` ``(N, 3, 3)`` to the hop vector and velocity of ``obs`` ``(N, 6)``
    (a `HopObservation`'s) and to ``action`` ``(N, 3)``; returns new ``(obs, action)``."""
    out = np.empty_like(obs)
    out[:, :3] = np.einsum("nij,nj->ni", matrices, obs[:, :3])
    out[:, 3:] = np.einsum("nij,nj->ni", matrices, obs[:, 3:])
    return out, np.einsum("nij,nj->ni", matrices, action)


class HopSymmetry(gym.Wrapper):
    """Training only: after each episode, store its steps again under random axis symmetries.

    A hop's dynamics (`uav.step_point_mass`: isotropic drag, a speed limit on the norm, actions
    in a box) and its reward (progress, step cost, hop bonus) do not change when the axes of the
    hop vector, the velocity and the action are permuted or flipped (`AXIS_SYMMETRIES`), so a
    flown step is also a valid step of the mirrored or rotated hop. Each step of a finished
    episode is passed to ``sink`` ``copies`` times, each under a symmetry drawn at random, with
    its flown reward; steps that collided are not copied (the world's obstacles have no such
    symmetry; the reward's proximity term, which depends on them, is copied as flown: the
    controller does not observe obstacles).

    Args:
        env: a `HopObservation` (or a wrapper of one with the same observation).
        sink: ``sink(transitions) -> int`` storing a dict of ``obs``, ``action``, ``next_obs``,
            ``reward``, ``terminated`` arrays (`rl.SAC.prefill`); may be set after the agent is
            built.
        copies: copies per step.
        seed: seed of the symmetry draws.
    """

    def __init__(
        self,
        env: gym.Env,
        sink: Callable[[dict], int] | None = None,
        *,
        copies: int = SYMMETRY_COPIES,
        seed: int = 0,
    ):
        super().__init__(env)
        if int(copies) < 0:
            raise InvalidInputError(f"HopSymmetry copies must be >= 0, got {copies}")
        self.sink = sink
        self.copies = int(copies)
        self.rng = np.random.default_rng(seed)
        self._steps: list[tuple] = []
        self._obs = np.zeros(env.observation_space.shape, np.float32)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._obs, self._steps = obs, []
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if not info["collision"]:
            self._steps.append((self._obs, np.asarray(action, np.float32), obs, reward, terminated))
        self._obs = obs
        if (terminated or truncated) and self.sink is not None and self._steps:
            for batch in self.copied():
                self.sink(batch)
        return obs, reward, terminated, truncated, info

    def copied(self) -> list[dict[str, np.ndarray]]:
        """``copies`` transformed copies of the episode's non-colliding steps so far."""
        obs, action, next_obs, reward, terminated = (
            np.asarray(column, dtype=np.float32) for column in zip(*self._steps, strict=True)
        )
        batches = []
        for _ in range(self.copies):
            m = AXIS_SYMMETRIES[self.rng.integers(len(AXIS_SYMMETRIES), size=len(obs))]
            o, a = transform_hop(m, obs, action)
            o1, _ = transform_hop(m, next_obs, action)
            batches.append(
                {"obs": o, "action": a, "next_obs": o1, "reward": reward, "terminated": terminated}
            )
        return batches


def train_rrt_rl(
    setup: TrainSetup,
    demos: Sequence | None = None,
    *,
    progress: bool = False,
    rrt_iterations: int = 500,
    symmetry_copies: int = SYMMETRY_COPIES,
    period: int = CONTROL_PERIOD,
) -> TrainedMethod:
    """Train the hop controller and return RRT-RL.

    SAC flies A* hops of the training scenarios for ``setup.env_steps`` env steps, deciding
    every ``period`` steps (`ActionRepeat`; ``period`` gradient steps per decision, so one per
    env step as every SAC learner), each decision also stored under ``symmetry_copies`` axis
    symmetries (`HopSymmetry`). The method plans RRT* (``rrt_iterations`` samples) on each
    evaluation scenario and flies its waypoints with the controller at the same period. The
    demonstrations are not used."""

    t0, log = time.perf_counter(), TrainLog()
    hops = HopObservation(train_env(setup, log, goal_radius=GOAL_RADIUS), astar_planner)
    env = HopSymmetry(ActionRepeat(hops, period), copies=symmetry_copies, seed=setup.seed)
    decisions = max(setup.env_steps // period, 1)
    base = sac_config(setup)
    config = sac_config(
        setup,
        buffer_size=(1 + symmetry_copies) * max(decisions, 1000),  # each decision and its copies
        learning_starts=max(base.learning_starts // period, 1),
        gradient_steps=period,
    )
    agent = SAC(env, config)
    env.sink = agent.prefill
    # Stop while one more decision still fits the env-step budget (an episode's last one is
    # shorter, so there are more decisions than env_steps // period).
    agent.learn(
        setup.env_steps,
        callback=lambda _: log.env_steps + period <= setup.env_steps,
        progress=progress,
    )
    global_planner = rrt_star_planner(rrt_iterations)

    def make_env(scenario: Scenario, cfg: EvalConfig) -> gym.Env:
        return HopObservation(scenario_env(scenario, cfg), global_planner)

    method = HopControllerMethod("rrt_rl", agent.predict, make_env, period)
    log.seconds = time.perf_counter() - t0
    return TrainedMethod(method, log, agent.predict)
