"""Reward features φ(s, a) and reward networks r_θ(φ(s), a) of IRL-TP (paper §3.2, Eq. 3–7).

`TransitionFeatures` turns batches of ``(obs, action, next_obs)`` of the corridor-wrapped
`HexNav3D-v0` (`irltp_lite.irl.corridor`) into the paper's features, in named groups that the
ablations can drop:

* ``clearance`` (clearance/risk): the 14 ray distances (minimum obstacle distance in various
  directions), the smallest planar ray, the cell's clearance, risk level and local density;
* ``heading``: cosine of the angle between the velocity and the corridor look-ahead direction,
  and between the velocity and the goal direction (0 at rest);
* ``kinematics``: speed, vertical speed, commanded acceleration ‖a‖ and the realised velocity
  change ‖v' − v‖;
* ``corridor``: distance to the corridor centre line and progress along it this step;
* ``goal``: remaining distance along the corridor and the cell's grid distance to the goal;
* ``action``: the action itself (``r_θ(φ(s), a)`` of Eq. 3).

Features are measured at ``s' = s_{t+1}`` (what the action led to) and standardised with the
expert's mean and standard deviation, so ‖μ_E − μ_π‖ (Eq. 14) is in expert standard deviations.
Two more columns, always present, mark the *absorbing* states after a success and after a
collision (see `irltp_lite.irl.irltp` for why). The networks: `RewardNet` of `irl.deep` (two
hidden ReLU layers, linear output, Eq. 4–5) or `LinearReward` (``r = w·φ``, Eq. 13 exactly).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from irltp_lite.errors import InvalidInputError
from irltp_lite.irl.deep import RewardNet

FEATURE_GROUPS: dict[str, tuple[str, ...]] = {
    "clearance": (),  # filled from the observation's ray names (14 rays + 4), see below
    "heading": ("heading_corridor", "heading_goal"),
    "kinematics": ("speed", "vertical_speed", "command", "velocity_change"),
    "corridor": ("corridor_distance", "corridor_progress"),
    "goal": ("remaining_distance", "goal_cell_distance"),
    "action": ("action_x", "action_y", "action_z"),
}
"""Reward-feature groups in column order (``clearance`` names depend on the ray sensors)."""
ALL_GROUPS: tuple[str, ...] = tuple(FEATURE_GROUPS)
TERMINAL_NAMES: tuple[str, str] = ("absorbing_goal", "absorbing_crash")


def _index(names: Sequence[str], name: str) -> int:
    try:
        return list(names).index(name)
    except ValueError:
        raise InvalidInputError(f"observation has no {name!r} column (corridor wrapper?)") from None


@dataclass(frozen=True)
class ObsLayout:
    """Column indices of the corridor-wrapped `HexNav3D-v0` observation used by the features."""

    goal: tuple[int, int, int]
    vel: tuple[int, int, int]
    rays: tuple[int, ...]
    planar_rays: tuple[int, ...]
    cell_clearance: int
    cell_risk: int
    cell_density: int
    cell_goal_distance: int
    corridor_vec: tuple[int, int, int]
    corridor_distance: int
    corridor_remaining: int

    @classmethod
    def from_names(cls, names: Sequence[str]) -> ObsLayout:
        """The layout of an observation with these column names (``env.observation_names``)."""
        rays = tuple(i for i, n in enumerate(names) if n.startswith("ray_"))
        if not rays:
            raise InvalidInputError("observation has no ray_* columns")
        planar = tuple(i for i in rays if names[i] not in ("ray_up", "ray_down"))
        idx = lambda n: _index(names, n)  # noqa: E731
        return cls(
            goal=(idx("goal_x"), idx("goal_y"), idx("goal_z")),
            vel=(idx("vel_x"), idx("vel_y"), idx("vel_z")),
            rays=rays,
            planar_rays=planar,
            cell_clearance=idx("cell_clearance"),
            cell_risk=idx("cell_risk"),
            cell_density=idx("cell_density_1"),
            cell_goal_distance=idx("cell_goal_distance"),
            corridor_vec=(idx("corridor_x"), idx("corridor_y"), idx("corridor_z")),
            corridor_distance=idx("corridor_distance"),
            corridor_remaining=idx("corridor_remaining"),
        )


class GoalSensor:
    """Whether observations of a (corridor-wrapped) `HexNav3D-v0` env lie within ``radius`` m of
    the goal, read from their goal-vector columns (``goal_x/y/z``, scaled by the world's
    extent): the agent's own sensing, never the task's success flag.

    Args:
        env: the env whose observations are read (its world's extent is read on first use).
        radius: the goal radius (m).
        noise_sigmas: widen the radius by this many σ of the env's position noise
            (``env.unwrapped.disturbance.position_noise``, 0 in calm worlds): under gusts the goal
            vector is read from the noisy sensed position, so at the bare radius arrivals just
            inside it read as outside (0: the bare radius).
    """

    def __init__(self, env, radius: float, noise_sigmas: float = 0.0) -> None:
        names = getattr(env, "observation_names", None) or env.unwrapped.observation_names
        self.columns = [_index(names, f"goal_{axis}") for axis in "xyz"]
        self.env, self.radius, self.noise_sigmas = env, float(radius), float(noise_sigmas)
        self._extent: np.ndarray | None = None
        self._reach = self.radius

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """``(N,)`` bool: within the (widened) goal radius, for ``(N, D)`` observations."""
        if self._extent is None:
            inner = self.env.unwrapped
            low, high = inner.scenario.world.bounds
            self._extent = (high - low).astype(np.float64)
            noise = getattr(inner, "disturbance", None)
            self._reach += self.noise_sigmas * (0.0 if noise is None else noise.position_noise)
        gap = np.asarray(obs, dtype=np.float64)[:, self.columns] * self._extent
        return np.linalg.norm(gap, axis=1) <= self._reach + 1e-3


def _cos(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Row-wise cosine of ``(N, 3)`` vectors; 0 where either is (near) zero."""
    nu, nv = np.linalg.norm(u, axis=1), np.linalg.norm(v, axis=1)
    ok = (nu > 1e-6) & (nv > 1e-6)
    return np.where(ok, (u * v).sum(axis=1) / np.maximum(nu * nv, 1e-12), 0.0)


class TransitionFeatures:
    """φ(s, a) ``(N, F)`` of transition batches, standardised, in selected groups.

    Args:
        observation_names: the wrapped env's ``observation_names``.
        groups: the feature groups to keep (subset of `ALL_GROUPS`, order ignored).
    """

    def __init__(self, observation_names: Sequence[str], groups: Sequence[str] = ALL_GROUPS):
        unknown = set(groups) - set(ALL_GROUPS)
        if unknown or not groups:
            raise InvalidInputError(
                f"feature groups must be a non-empty subset of {ALL_GROUPS}, got {tuple(groups)}"
            )
        self.layout = ObsLayout.from_names(tuple(observation_names))
        self.groups = tuple(g for g in ALL_GROUPS if g in groups)
        ray_names = tuple(observation_names[i] for i in self.layout.rays)
        clearance = ray_names + ("min_planar_ray", "cell_clearance", "cell_risk", "cell_density")
        names = {**FEATURE_GROUPS, "clearance": clearance}
        self.group_names = {g: names[g] for g in self.groups}
        self.names: tuple[str, ...] = sum((names[g] for g in self.groups), ()) + TERMINAL_NAMES
        self.n_features = len(self.names)
        self.mean = np.zeros(self.n_features)
        self.scale = np.ones(self.n_features)

    def raw(self, obs: np.ndarray, action: np.ndarray, next_obs: np.ndarray) -> np.ndarray:
        """Unstandardised φ ``(N, F)`` (terminal columns 0) of ``(N, D), (N, 3), (N, D)``."""
        lay = self.layout
        obs = np.asarray(obs, dtype=np.float64).reshape(-1, np.shape(obs)[-1])
        nxt = np.asarray(next_obs, dtype=np.float64).reshape(obs.shape)
        act = np.asarray(action, dtype=np.float64).reshape(len(obs), -1)
        vel, vel0 = nxt[:, lay.vel], obs[:, lay.vel]
        parts = []
        for g in self.groups:
            if g == "clearance":
                parts += [
                    nxt[:, lay.rays],
                    nxt[:, lay.planar_rays].min(axis=1, keepdims=True),
                    nxt[:, [lay.cell_clearance, lay.cell_risk, lay.cell_density]],
                ]
            elif g == "heading":
                parts.append(
                    np.column_stack(
                        [_cos(vel, nxt[:, lay.corridor_vec]), _cos(vel, nxt[:, lay.goal])]
                    )
                )
            elif g == "kinematics":
                parts.append(
                    np.column_stack(
                        [
                            np.linalg.norm(vel, axis=1),
                            np.abs(vel[:, 2]),
                            np.linalg.norm(act, axis=1),
                            np.linalg.norm(vel - vel0, axis=1),
                        ]
                    )
                )
            elif g == "corridor":
                progress = obs[:, lay.corridor_remaining] - nxt[:, lay.corridor_remaining]
                parts.append(np.column_stack([nxt[:, lay.corridor_distance], progress]))
            elif g == "goal":
                parts.append(nxt[:, [lay.corridor_remaining, lay.cell_goal_distance]])
            else:  # action
                parts.append(act)
        parts.append(np.zeros((len(obs), 2)))
        return np.concatenate(parts, axis=1)

    def fit(self, raw: np.ndarray) -> TransitionFeatures:
        """Set the standardisation from (expert) raw features ``(N, F)``; returns self.

        Constant columns keep scale 1 (a floor of 1e-3 elsewhere); terminal columns stay raw.
        """
        raw = np.asarray(raw, dtype=np.float64)
        std = raw.std(axis=0)
        self.mean = raw.mean(axis=0)
        self.scale = np.where(std > 1e-3, std, 1.0)
        self.mean[-2:], self.scale[-2:] = 0.0, 1.0
        return self

    def __call__(self, obs: np.ndarray, action: np.ndarray, next_obs: np.ndarray) -> np.ndarray:
        """Standardised φ ``(N, F)`` float32."""
        return ((self.raw(obs, action, next_obs) - self.mean) / self.scale).astype(np.float32)

    def absorbing(self, kind: str) -> np.ndarray:
        """φ ``(F,)`` of the absorbing state after ``"goal"`` or ``"crash"`` (other features 0,
        i.e. the expert mean)."""
        out = np.zeros(self.n_features, dtype=np.float32)
        out[self.n_features - 2 + {"goal": 0, "crash": 1}[kind]] = 1.0
        return out


class LinearReward(nn.Module):
    """``r_θ(x) = w · x`` (no bias): the reward of Eq. 13, whose gradient ascent step on the
    MaxEnt likelihood is exactly ``μ_E − μ_π``."""

    def __init__(self, n_inputs: int) -> None:
        super().__init__()
        self.weight = nn.Parameter(torch.zeros(n_inputs))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x @ self.weight


def make_reward_net(n_inputs: int, hidden: tuple[int, int] | None, seed: int) -> nn.Module:
    """`RewardNet` (Eq. 3–5) with ``hidden`` widths, or `LinearReward` when ``hidden`` is None;
    initialised from ``seed`` without touching the global torch RNG."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        return LinearReward(n_inputs) if hidden is None else RewardNet(n_inputs, tuple(hidden))


def discount_weights(t: np.ndarray, episode: np.ndarray, gamma: float) -> np.ndarray:
    """Weights ``(1 − γ) γ^t / M`` of Eq. 6–7 per row (``M`` distinct episodes), so that
    ``weights @ φ`` is the (1 − γ)-normalised discounted feature expectation μ."""
    n_episodes = max(len(np.unique(episode)), 1)
    return (1.0 - gamma) * np.power(gamma, np.asarray(t, dtype=np.float64)) / n_episodes


def feature_expectation(features: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """μ = Σ_rows w · φ ``(F,)`` (Eq. 6 for the expert, Eq. 7 for the agent)."""
    return np.asarray(weights, dtype=np.float64) @ np.asarray(features, dtype=np.float64)
