"""The trajectory buffer D_π of Algorithm 1 (lines 6, 23) as a gymnasium wrapper, with the env
RNG snapshots that let a checkpoint re-create the episode in progress."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from irltp_lite.errors import InvalidInputError


def _env_layers(env: gym.Env) -> list[gym.Env]:
    """``env``, the env it wraps, and so on down to the unwrapped env."""
    layers = [env]
    while isinstance(layers[-1], gym.Wrapper):
        layers.append(layers[-1].env)
    return layers


def env_rng_states(env: gym.Env) -> dict[str, Any]:
    """States of every ``numpy.random.Generator`` attribute of ``env`` and the envs it wraps,
    keyed ``"<depth>.<attribute>"`` (depth 0 = ``env``); a gymnasium env not seeded yet gives
    ``None`` for its ``_np_random``."""
    out: dict[str, Any] = {}
    for depth, layer in enumerate(_env_layers(env)):
        for name, value in vars(layer).items():
            if isinstance(value, np.random.Generator):
                out[f"{depth}.{name}"] = value.bit_generator.state
            elif name == "_np_random" and value is None:
                out[f"{depth}.{name}"] = None
    return out


def set_env_rng_states(env: gym.Env, states: Mapping[str, Any], where: str = "env") -> None:
    """Put the generators of `env_rng_states` back (a generator missing now is created).

    Raises:
        InvalidInputError: ``env`` has fewer layers than the envs the states came from.
    """
    layers = _env_layers(env)
    for key, state in states.items():
        depth, name = key.split(".", 1)
        if int(depth) >= len(layers):
            raise InvalidInputError(f"{where}: env has no wrapper layer {depth} (state {key!r})")
        layer = layers[int(depth)]
        if state is None:
            setattr(layer, name, None)
            continue
        gen = getattr(layer, name, None)
        if not isinstance(gen, np.random.Generator):
            kind = getattr(np.random, str(state.get("bit_generator")), None)
            if not (isinstance(kind, type) and issubclass(kind, np.random.BitGenerator)):
                raise InvalidInputError(f"{where}: RNG state {key!r} is no numpy bit generator")
            gen = np.random.Generator(kind())
            setattr(layer, name, gen)
        gen.bit_generator.state = state


class TrajectoryRecorder(gym.Wrapper):
    """Records every step ``(obs, action, next_obs, t, episode, terminated)`` the agent takes
    (the trajectory buffer D_π of Alg. 1 lines 6, 23); `drain` empties it.

    For checkpoints it also keeps what re-creates the episode in progress: the RNG states of
    the wrapped envs just before its ``reset`` (`env_rng_states`), the reset arguments and the
    actions since (`state_dict` / `load_state_dict` replay them).
    """

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self._rows: list[tuple] = []
        self._obs: np.ndarray | None = None
        self._t = 0
        self._episode = -1
        self._reset_rng: dict[str, Any] = {}
        self._reset_kwargs: dict[str, Any] = {}
        self._actions: list[np.ndarray] = []

    @property
    def obs(self) -> np.ndarray | None:
        """The observation of the episode in progress (None before the first reset)."""
        return self._obs

    def reset(self, **kwargs):
        self._reset_rng, self._reset_kwargs = env_rng_states(self.env), dict(kwargs)
        self._actions = []
        obs, info = self.env.reset(**kwargs)
        self._obs, self._t = obs, 0
        self._episode += 1
        return obs, info

    def step(self, action):
        self._actions.append(np.array(action, copy=True))
        next_obs, reward, terminated, truncated, info = self.env.step(action)
        act = np.asarray(action, dtype=np.float32).reshape(-1)
        row = (self._obs, act, next_obs, self._t, self._episode, bool(terminated))
        self._rows.append(row)
        self._obs, self._t = next_obs, self._t + 1
        return next_obs, reward, terminated, truncated, info

    def drain(self) -> dict[str, np.ndarray]:
        """The recorded rows as arrays (``obs`` (N, D), ``action`` (N, A), ``next_obs``, ``t``,
        ``episode``, ``terminated`` (N,)), and forget them. No task-success flag is kept: a
        learner tells goal from crash by its own observation."""
        rows, self._rows = self._rows, []
        if not rows:
            raise InvalidInputError("TrajectoryRecorder.drain: no steps were recorded")
        cols = list(zip(*rows, strict=True))
        keys = ("obs", "action", "next_obs", "t", "episode", "terminated")
        return {k: np.asarray(c) for k, c in zip(keys, cols, strict=True)}

    def state_dict(self) -> dict[str, Any]:
        """Pending rows, counters, the current episode's reset RNG states, reset arguments and
        actions (tensors), and the wrapped envs' RNG states now (for a checkpoint)."""
        rows = None
        if self._rows:
            cols = list(zip(*self._rows, strict=True))
            rows = {
                "obs": torch.as_tensor(np.stack(cols[0])),
                "action": torch.as_tensor(np.stack(cols[1])),
                "next_obs": torch.as_tensor(np.stack(cols[2])),
                "t": [int(v) for v in cols[3]],
                "episode": [int(v) for v in cols[4]],
                "terminated": [bool(v) for v in cols[5]],
            }
        actions = torch.as_tensor(np.stack(self._actions)) if self._actions else None
        return {
            "rows": rows,
            "obs": None if self._obs is None else torch.as_tensor(np.array(self._obs)),
            "t": self._t,
            "episode": self._episode,
            "reset_rng": self._reset_rng,
            "reset_kwargs": self._reset_kwargs,
            "actions": actions,
            "env_rng": env_rng_states(self.env),
        }

    def load_state_dict(self, state: Mapping[str, Any], where: str = "checkpoint") -> None:
        """Restore `state_dict`: replay the episode in progress on the wrapped env (its RNGs as
        at that episode's reset, the same reset arguments and actions), check that it arrives
        at the saved observation, then set the RNGs as they were at save time.

        Raises:
            InvalidInputError: the replay does not reproduce the saved observation (another
                env, or a non-deterministic one).
        """
        if state["obs"] is not None:
            set_env_rng_states(self.env, state["reset_rng"], where)
            obs, _ = self.env.reset(**dict(state["reset_kwargs"]))
            actions = [] if state["actions"] is None else list(state["actions"].numpy())
            for a in actions:
                obs = self.env.step(a)[0]
            if not np.array_equal(np.asarray(obs), state["obs"].numpy()):
                raise InvalidInputError(
                    f"{where}: replaying the episode in progress ({len(actions)} steps) does not "
                    "reach the saved observation (another env or scenario set?)"
                )
            self._obs = obs
            self._actions = actions
        else:
            self._obs, self._actions = None, []
        set_env_rng_states(self.env, state["env_rng"], where)
        self._reset_rng = dict(state["reset_rng"])
        self._reset_kwargs = dict(state["reset_kwargs"])
        self._t, self._episode = int(state["t"]), int(state["episode"])
        self._rows = []
        rows = state["rows"]
        if rows is not None:
            self._rows = list(
                zip(
                    list(rows["obs"].numpy()),
                    list(rows["action"].numpy()),
                    list(rows["next_obs"].numpy()),
                    rows["t"],
                    rows["episode"],
                    rows["terminated"],
                    strict=True,
                )
            )
