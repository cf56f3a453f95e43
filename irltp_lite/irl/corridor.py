"""Flight-corridor observations for the continuous hex environments (IRL-TP §3.2, φ(s)).

The paper's state features include "the distance from the centre of the flight corridor"
(§3.2). A policy that senses only locally (goal vector, velocity, rays, cell features) cannot
find its way through a dense world, so continuous policies fly `HexNav3D-v0` wrapped in
`CorridorObservation`: at each reset it plans the episode's corridor centre line on the
episode's scenario and appends to the observation

* ``corridor_x, corridor_y, corridor_z``: the vector from the UAV to the look-ahead point, the
  point ``lookahead`` metres further along the centre line than the UAV's projection on it,
  divided by ``lookahead + size`` and clipped to [-1, 1];
* ``corridor_distance``: distance to the centre line / ``size``, clipped to [0, 1];
* ``corridor_remaining``: length of the centre line left after the projection / the world's
  diagonal, clipped to [0, 1].

Before them (``dynamics``, on for every continuous method, off for the discrete env), what the experts'
disturbance observer (`uav.TrackingGains.gust_observer`) reads, so that the observation is
Markov under gusts and lag:

* ``command_x, command_y, command_z``: the last command sent to the env (the action of the
  previous step, in [-1, 1]; 0 at reset);
* ``accel_x, accel_y, accel_z``: the measured acceleration ``(v_t − v_{t−1}) / dt`` (the
  velocity is observed) / ``max_accel``, clipped to [-2, 2]; 0 at reset.

With both, ``accel · max_accel − (max_accel · command − drag · v)`` is the gust (plus the lag's
share) the last step met, the observer's measurement.

Where the centre line comes from (``source``; the observation layout is the same for all):

* ``"learned"``: a method's own planner, ``planner(scenario) -> waypoints (K, 3)``, or a
  learned cell reward (`irl.cell_reward.CellReward`), planned on by
  `irl.reward_planner.RewardPlanner` (soft value iteration on the reward, the most likely
  path, `experts.safe_smooth`): the paper's corridor generation.
* ``"shortest"``: unit-cost A* (`planners.astar`) smoothed by `experts.safe_smooth`: no
  learning, open to every method.
* ``"expert"`` (the default, for compatibility): the expert's own planner
  (`experts.plan_expert_path`: clearance-weighted A* and the same smoothing). An **oracle** on
  held-out worlds: only rows labelled as such may use it.

No expert flight is ever used to build a corridor. Speed: the centre line is a polyline of
``K`` points; each step projects the position on all ``K - 1`` segments at once (numpy, no
Python loop over segments) and finds the look-ahead segment by ``searchsorted`` on the
cumulative arc length. Corridors are cached per scenario (world, start, goal), so training on a
fixed set of scenarios plans each one once; ``reset`` reports the planning time.
"""

from __future__ import annotations

import bisect
import math
import time
from collections import OrderedDict
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from irltp_lite.demos.experts import plan_expert_path, safe_smooth
from irltp_lite.errors import InvalidInputError
from irltp_lite.irl.reward_planner import RewardPlanner
from irltp_lite.planning.grid import astar

CORRIDOR_FEATURE_NAMES: tuple[str, ...] = (
    "corridor_x",
    "corridor_y",
    "corridor_z",
    "corridor_distance",
    "corridor_remaining",
)
N_CORRIDOR_FEATURES = len(CORRIDOR_FEATURE_NAMES)
DYNAMICS_FEATURE_NAMES: tuple[str, ...] = (
    "command_x",
    "command_y",
    "command_z",
    "accel_x",
    "accel_y",
    "accel_z",
)
N_DYNAMICS_FEATURES = len(DYNAMICS_FEATURE_NAMES)
ACCEL_CLIP = 2.0
"""Bound of the normalised measured acceleration (gusts can push it beyond ±max_accel)."""


class Corridor:
    """A corridor centre line with vectorised projection (all of it precomputed at build).

    Args:
        points: ``(K, 3)`` centre-line vertices (m), start first, goal last.
    """

    def __init__(self, points: np.ndarray):
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        if len(pts) == 1:  # start == goal: a degenerate segment keeps the maths uniform
            pts = np.concatenate([pts, pts])
        self.points = pts
        self.a = np.ascontiguousarray(pts[:-1])  # (K-1, 3) segment starts
        self.seg = np.diff(pts, axis=0)  # (K-1, 3)
        self.seg_len = np.linalg.norm(self.seg, axis=1)  # (K-1,)
        seg_sq = self.seg_len**2
        self.inv_sq = 1.0 / np.maximum(seg_sq, 1e-12)
        self.cum = np.concatenate([[0.0], np.cumsum(self.seg_len)])  # (K,) arc length at vertices
        self.length = float(self.cum[-1])
        # Projection by expanding |p - a - t s|² so one (2(K-1), 3) @ (3,) product per call
        # gives every segment's dot products: rows [seg; a], constants a·s, |a|², |s|².
        self._mat = np.concatenate([self.seg, self.a])
        self._a_dot_s = np.einsum("kd,kd->k", self.a, self.seg)
        self._a_sq = np.einsum("kd,kd->k", self.a, self.a)
        self._seg_sq = seg_sq
        self._n = len(self.seg)
        self._seg_list = self.seg.tolist()
        self._a_list = self.a.tolist()
        self._cum_list = self.cum.tolist()
        self._len_list = self.seg_len.tolist()

    def project(self, p: np.ndarray) -> tuple[float, float, int]:
        """Nearest point of the centre line to ``p`` ``(3,)``, all segments at once.

        With ``s_k`` a segment, ``a_k`` its start, the nearest parameter is
        ``t_k = clip((p − a_k)·s_k / |s_k|², 0, 1)`` and the squared distance
        ``|p − a_k|² − 2 t_k (p − a_k)·s_k + t_k² |s_k|²``.

        Returns:
            ``(distance, arc, k)``: the distance (m), the arc length (m) of the nearest point
            along the line, and its segment index. Ties go to the earliest segment.
        """
        p = np.asarray(p, dtype=np.float64)
        m = self._mat @ p  # (2(K-1),): s_k·p then a_k·p
        n = self._n
        dot = m[:n] - self._a_dot_s  # (p − a_k)·s_k
        t = np.minimum(np.maximum(dot * self.inv_sq, 0.0), 1.0)
        d2 = (p @ p - 2.0 * m[n:] + self._a_sq) + t * (t * self._seg_sq - 2.0 * dot)
        k = int(d2.argmin())
        tk = float(t[k])
        return (
            math.sqrt(max(float(d2[k]), 0.0)),
            self._cum_list[k] + tk * self._len_list[k],
            k,
        )

    def point_at(self, arc: float) -> tuple[float, float, float]:
        """The point ``(x, y, z)`` at arc length ``arc`` (clipped to ``[0, length]``)."""
        arc = min(max(arc, 0.0), self.length)
        k = min(bisect.bisect_right(self._cum_list, arc) - 1, self._n - 1)
        seg_len = self._len_list[k]
        t = (arc - self._cum_list[k]) / seg_len if seg_len > 0 else 0.0
        (ax, ay, az), (sx, sy, sz) = self._a_list[k], self._seg_list[k]
        return ax + t * sx, ay + t * sy, az + t * sz


def plan_corridor(scenario) -> Corridor:
    """The safe route from ``scenario.start`` to ``scenario.goal`` (`experts.plan_expert_path`).

    Raises:
        NoPathError: the goal is unreachable.
    """
    return Corridor(expert_waypoints(scenario))


def shortest_waypoints(scenario, *, margin: float = 2.0) -> np.ndarray:
    """Unit-cost A* from ``scenario.start`` to ``scenario.goal``, `experts.safe_smooth`-ed.

    Raises:
        NoPathError: the goal is unreachable.
    """

    path = astar(scenario.world, scenario.start, scenario.goal)
    return safe_smooth(scenario.world, path.points, margin=margin)


def expert_waypoints(scenario) -> np.ndarray:
    """The expert planner's centre line (`experts.plan_expert_path`): an oracle."""

    return plan_expert_path(scenario.world, scenario.start, scenario.goal)[1]


CORRIDOR_SOURCES = ("learned", "shortest", "expert")


def corridor_planner(source: str, planner: Any = None) -> Callable[[Any], np.ndarray]:
    """``scenario -> waypoints (K, 3)`` of a corridor ``source`` (module docstring).

    Args:
        source: ``"learned"``, ``"shortest"`` or ``"expert"``.
        planner: for ``"learned"`` only (required): a callable ``scenario -> waypoints`` or an
            object with ``cell_move_reward`` (a learned cell reward).
    """

    if source not in CORRIDOR_SOURCES:
        raise InvalidInputError(
            f"unknown corridor source {source!r}; use one of {CORRIDOR_SOURCES}"
        )
    if (planner is not None) != (source == "learned"):
        raise InvalidInputError("a corridor planner is given with source='learned' and only then")
    if source == "shortest":
        return shortest_waypoints
    if source == "expert":
        return expert_waypoints
    if hasattr(planner, "cell_move_reward"):
        return RewardPlanner(planner)
    if not callable(planner):
        raise InvalidInputError(
            f"planner must be callable or a learned cell reward, got {type(planner).__name__}"
        )
    return planner


class CorridorObservation(gym.ObservationWrapper):
    """Appends the dynamics and corridor features (module docstring) to a `HexNav3DEnv`
    observation.

    ## Observation space
    The inner ``Box`` (31 for `HexNav3D-v0`), then ``DYNAMICS_FEATURE_NAMES`` (with
    ``dynamics``: 3 in [-1, 1], 3 in [-2, 2]), then ``CORRIDOR_FEATURE_NAMES`` (3 in [-1, 1],
    2 in [0, 1]), always last; ``observation_names`` extends the inner names.

    ## Info
    The inner info plus ``task_reward`` (the inner env's reward, i.e. the hand-made reward
    unless the inner env was given another), so `baselines.base.EpisodeRecorder` logs it
    whatever reward a learner optimises; ``reset`` adds ``corridor_length`` (m),
    ``corridor_seconds`` (the time its planning took, also on a cache hit: Fig. 5's corridor
    time) and ``corridor_source``. After ``reset``, ``corridor`` is the episode's `Corridor` and
    ``diagonal`` its world's diagonal (m, the ``corridor_remaining`` scale).

    Args:
        env: a `HexNav3DEnv` (or a wrapper of one) whose info carries ``sensed_position`` (the
            position the corridor features are read from: noisy under a disturbance).
        lookahead: metres ahead of the projection of the look-ahead point (default 5 m).
        cache_size: corridors kept (keyed by the world's occupancy, start and goal).
        source: ``"learned"``, ``"shortest"`` or ``"expert"`` (module docstring).
        planner: with ``source="learned"``: ``scenario -> waypoints (K, 3)`` or a learned cell
            reward (`irl.cell_reward.CellReward`).
        dynamics: append the last command and the measured acceleration (module docstring);
            default: when the env's actions are continuous (a ``Box``), never for a discrete one.
    """

    def __init__(
        self,
        env: gym.Env,
        lookahead: float = 5.0,
        cache_size: int = 1024,
        *,
        source: str = "expert",
        planner: Any = None,
        dynamics: bool | None = None,
    ):
        super().__init__(env)
        self.source = source
        self._plan = corridor_planner(source, planner)
        inner = env.observation_space
        if dynamics is None:
            dynamics = isinstance(env.action_space, spaces.Box)
        c = ACCEL_CLIP
        extra_low = [-1.0, -1.0, -1.0, -c, -c, -c] if dynamics else []
        extra_high = [1.0, 1.0, 1.0, c, c, c] if dynamics else []
        low = np.concatenate([inner.low, extra_low, [-1.0, -1.0, -1.0, 0.0, 0.0]])
        high = np.concatenate([inner.high, extra_high, [1.0, 1.0, 1.0, 1.0, 1.0]])
        self.observation_space = spaces.Box(
            low.astype(np.float32), high.astype(np.float32), dtype=np.float32
        )
        self._dim = len(low)
        self._inner_dim = len(inner.low)
        self.dynamics = bool(dynamics)
        base = env.unwrapped
        self.observation_names = (
            tuple(getattr(base, "observation_names", ()))
            + (DYNAMICS_FEATURE_NAMES if dynamics else ())
            + CORRIDOR_FEATURE_NAMES
        )
        self._inv_accel = 1.0 / float(base.params.max_accel) if dynamics else 0.0
        self._dyn = np.zeros(N_DYNAMICS_FEATURES, dtype=np.float32)
        self.lookahead = float(lookahead)
        self.size = float(base.layout.size)
        self._cache: OrderedDict[tuple, tuple[Corridor, float]] = OrderedDict()
        self._cache_size = int(cache_size)
        self.corridor: Corridor | None = None
        self.diagonal = math.nan  # the episode's world diagonal (m), set by reset
        self._position = np.zeros(3)
        self._out = np.empty(N_CORRIDOR_FEATURES, dtype=np.float32)

    def set_planner(self, planner: Any) -> None:
        """Replace the ``"learned"`` source's planner (e.g. after the reward was updated) and
        forget every cached corridor."""
        self._plan = corridor_planner(self.source, planner)
        self._cache.clear()

    def _corridor_for(self, scenario) -> tuple[Corridor, float]:
        world = scenario.world
        key = (
            world.occupancy.shape,
            np.packbits(world.occupancy).tobytes(),  # content, not identity: resets rebuild worlds
            tuple(scenario.start.tolist()),
            tuple(scenario.goal.tolist()),
        )
        hit = self._cache.get(key)
        if hit is not None:
            self._cache.move_to_end(key)
            return hit
        t0 = time.perf_counter()
        entry = (Corridor(self._plan(scenario)), time.perf_counter() - t0)
        self._cache[key] = entry
        if len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)
        return entry

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        base = self.env.unwrapped
        self.corridor, seconds = self._corridor_for(base.scenario)
        low, high = base.scenario.world.bounds
        self.diagonal = float(np.linalg.norm(high - low))
        self._inv_diag = 1.0 / self.diagonal
        self._position = np.asarray(info["sensed_position"], dtype=np.float64)
        self._dyn[:] = 0.0
        info["corridor_length"] = self.corridor.length
        info["corridor_seconds"] = seconds
        info["corridor_source"] = self.source
        return self.observation(obs), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._position = info["sensed_position"]  # what the UAV senses (noisy under gusts)
        if self.dynamics:
            self._dyn[:3] = np.clip(np.asarray(action, dtype=np.float64).reshape(3), -1.0, 1.0)
            accel = np.asarray(info["acceleration"], dtype=np.float64) * self._inv_accel
            self._dyn[3:] = np.clip(accel, -ACCEL_CLIP, ACCEL_CLIP)
        info["task_reward"] = float(info.get("task_reward", reward))
        return self.observation(obs), reward, terminated, truncated, info

    def corridor_features(self, position: np.ndarray) -> np.ndarray:
        """The 5 corridor features ``(5,)`` float32 at ``position`` ``(3,)`` (m)."""
        c = self.corridor
        dist, arc, _ = c.project(position)
        x, y, z = c.point_at(arc + self.lookahead)
        px, py, pz = position.tolist()
        k = 1.0 / (self.lookahead + self.size)
        out = self._out
        out[0] = min(max((x - px) * k, -1.0), 1.0)
        out[1] = min(max((y - py) * k, -1.0), 1.0)
        out[2] = min(max((z - pz) * k, -1.0), 1.0)
        out[3] = min(dist / self.size, 1.0)
        out[4] = min((c.length - arc) * self._inv_diag, 1.0)
        return out.copy()

    def observation(self, observation: np.ndarray) -> np.ndarray:
        out = np.empty(self._dim, dtype=np.float32)
        n = self._inner_dim
        out[:n] = observation
        if self.dynamics:
            out[n : n + N_DYNAMICS_FEATURES] = self._dyn
        out[self._dim - N_CORRIDOR_FEATURES :] = self.corridor_features(self._position)
        return out


def corridor_env(env: gym.Env, **kwargs: Any) -> CorridorObservation:
    """``CorridorObservation(env, **kwargs)`` (a shorthand for ``make_env`` factories)."""
    return CorridorObservation(env, **kwargs)
