"""Expert demonstrations as transitions ``(obs, action, next_obs)`` of `HexNav3D-v0`.

Every learner that imitates the expert in the continuous environment (BC, GAIL, AIRL, IRL-TP's
μ_E of Eq. 6 and its expert-based initialisation) needs the expert's flights in the policy's own
observation space. The experts fly the same point-mass dynamics as the environment
(`irltp_lite.geo.uav`), so replaying a demonstration's actions from its start reproduces its flight
step by step and yields exactly the observations a policy would have seen.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from irltp_lite.demos.experts import Demonstration
from irltp_lite.envs.hexnav3d import HexNav3DEnv
from irltp_lite.errors import InvalidInputError


@dataclass(frozen=True, eq=False)
class Transitions:
    """Stacked transitions of many episodes (row ``i`` is one step).

    Attributes:
        obs, next_obs: ``(N, D)`` float32 observations before and after the step.
        actions: ``(N, A)`` float32 actions in [-1, 1].
        terminated: ``(N,)`` bool, the episode ended at this step by success or collision.
        episode: ``(N,)`` int, index of the demonstration the step came from.
        t: ``(N,)`` int, time step within its episode (for the discount γ^t of Eq. 6).
    """

    obs: np.ndarray
    actions: np.ndarray
    next_obs: np.ndarray
    terminated: np.ndarray
    episode: np.ndarray
    t: np.ndarray

    def __len__(self) -> int:
        return len(self.obs)

    @property
    def n_episodes(self) -> int:
        return int(self.episode.max()) + 1 if len(self) else 0


REPLAY_TOLERANCE = 0.5
"""Largest distance (m) between a replayed and the demonstrated position that `replay` accepts
with ``strict``."""


def replay(env, demo: Demonstration, *, strict: bool = False) -> Transitions:
    """Replay ``demo.actions`` in ``env`` (a `HexNav3DEnv` fixed to the demo's scenario and
    disturbance, or a wrapper of one, e.g. `demo_env`), reset with the seed the demonstration's
    disturbances were drawn from, so the gusts, lag and sensing noise are the ones the expert
    met and the observations are what it sensed; stops when the environment ends the episode.

    Raises:
        InvalidInputError: with ``strict``, the replayed flight leaves the demonstrated one by
            more than `REPLAY_TOLERANCE` (another env, disturbance or seed than the flight's).
    """
    obs, _ = env.reset(seed=max(demo.seed, 0))
    rows_obs, rows_next, rows_act, rows_term = [], [], [], []
    for t, action in enumerate(np.asarray(demo.actions, dtype=np.float32)):
        next_obs, _, terminated, truncated, info = env.step(action)
        gap = float(np.linalg.norm(np.asarray(info["position"]) - demo.positions[t + 1]))
        if strict and gap > REPLAY_TOLERANCE:
            raise InvalidInputError(
                f"replaying demonstration (seed {demo.seed}) leaves its flight by {gap:.2f} m at "
                f"step {t} (another env, disturbance or seed than the flight's)"
            )
        rows_obs.append(obs), rows_next.append(next_obs), rows_act.append(action)
        rows_term.append(terminated)
        obs = next_obs
        if terminated or truncated:
            break
    n = len(rows_obs)
    dim = env.observation_space.shape[0]
    return Transitions(
        obs=np.asarray(rows_obs, dtype=np.float32).reshape(n, dim),
        actions=np.asarray(rows_act, dtype=np.float32).reshape(n, -1),
        next_obs=np.asarray(rows_next, dtype=np.float32).reshape(n, dim),
        terminated=np.asarray(rows_term, dtype=bool),
        episode=np.zeros(n, dtype=np.int64),
        t=np.arange(n, dtype=np.int64),
    )


def concatenate(parts: Sequence[Transitions]) -> Transitions:
    """Stack transitions of several episodes, renumbering their ``episode`` indices."""
    if not parts:
        raise InvalidInputError("no transitions to concatenate")
    offsets = np.cumsum([0] + [p.n_episodes for p in parts[:-1]])
    return Transitions(
        obs=np.concatenate([p.obs for p in parts]),
        actions=np.concatenate([p.actions for p in parts]),
        next_obs=np.concatenate([p.next_obs for p in parts]),
        terminated=np.concatenate([p.terminated for p in parts]),
        episode=np.concatenate([p.episode + o for p, o in zip(parts, offsets, strict=True)]),
        t=np.concatenate([p.t for p in parts]),
    )


def expert_transitions(
    demos: Sequence[Demonstration],
    make_env: Callable[[Demonstration], object],
    *,
    strict: bool = False,
) -> Transitions:
    """Transitions of every successful demonstration, each replayed in ``make_env(demo)``
    (`replay`, with ``strict``)."""
    parts = [replay(make_env(d), d, strict=strict) for d in demos if d.success]
    if not parts:
        raise InvalidInputError("none of the demonstrations succeeded: no expert transitions")
    return concatenate(parts)


def demo_env(demo: Demonstration, **env_kwargs):
    """A `HexNav3DEnv` fixed to the demonstration's world, start, goal and disturbance."""

    env_kwargs.setdefault("max_steps", len(demo.actions) + 1)
    env_kwargs.setdefault("disturbance", demo.disturbance)
    return HexNav3DEnv(world=demo.world, start=demo.start, goal=demo.goal, **env_kwargs)


def select_episodes(tr: Transitions, keep: np.ndarray) -> Transitions:
    """The transitions of the episodes whose index ``keep`` ``(n_episodes,)`` marks, their
    episodes renumbered 0, 1, … in order."""
    keep = np.asarray(keep, dtype=bool)
    rows = keep[tr.episode]
    _, episode = np.unique(tr.episode[rows], return_inverse=True)
    return Transitions(
        obs=tr.obs[rows],
        actions=tr.actions[rows],
        next_obs=tr.next_obs[rows],
        terminated=tr.terminated[rows],
        episode=episode.astype(np.int64).reshape(-1),
        t=tr.t[rows],
    )


def split_heldout(tr: Transitions, fraction: float) -> tuple[Transitions, Transitions]:
    """``(kept, held_out)``: the last ``ceil(fraction × n_episodes)`` whole episodes held out.

    Raises:
        InvalidInputError: fewer than 2 episodes (nothing would be left on one side).
    """
    n = tr.n_episodes
    if n < 2:
        raise InvalidInputError(f"holding out demonstrations needs at least 2 of them, got {n}")
    n_out = min(max(1, int(np.ceil(fraction * n))), n - 1)
    held = np.arange(n) >= n - n_out
    return select_episodes(tr, ~held), select_episodes(tr, held)
