"""A preallocated replay buffer of (s, a, s', r, terminated) rows (IRL-TP Alg. 1 lines 11, 13).

One float32 array of shape (capacity, 2·obs_dim + act_dim + 2) holds every transition, so a
mini-batch is one ``np.take`` into a preallocated output that torch reads without a copy.
Memory: ``capacity · (2·obs_dim + act_dim + 2) · 4`` bytes, e.g. 36 MB for Pendulum (3, 1) at
10^6 transitions (`ReplayBuffer.nbytes`).
"""

from __future__ import annotations

import numpy as np
import torch

from irltp_lite.errors import InvalidInputError


class ReplayBuffer:
    """Circular buffer; columns ``[obs | action | next_obs | reward | terminated]``.

    Args:
        obs_dim: observation size.
        act_dim: action size (actions are stored squashed, in [−1, 1]).
        capacity: number of transitions kept (oldest overwritten first).
        batch_size: rows of the preallocated sample output.
    """

    def __init__(self, obs_dim: int, act_dim: int, capacity: int, batch_size: int) -> None:
        self.obs_dim, self.act_dim, self.capacity = obs_dim, act_dim, capacity
        self.width = 2 * obs_dim + act_dim + 2
        self.data = np.zeros((capacity, self.width), dtype=np.float32)
        self.pos = 0
        self.size = 0
        o, a = obs_dim, act_dim
        self.obs_slice = slice(0, o)
        self.act_slice = slice(o, o + a)
        self.next_obs_slice = slice(o + a, 2 * o + a)
        self.reward_col = 2 * o + a
        self.terminated_col = 2 * o + a + 1
        self._batch = np.empty((batch_size, self.width), dtype=np.float32)
        self.batch_tensor = torch.from_numpy(self._batch)  # shares memory with self._batch

    @property
    def nbytes(self) -> int:
        """Bytes held by the transition array (the preallocated part, full or not)."""
        return self.data.nbytes

    @property
    def batch(self) -> np.ndarray:
        """The numpy array behind `batch_tensor`: the rows of the last `sample` (reused)."""
        return self._batch

    def __len__(self) -> int:
        return self.size

    def add(
        self,
        obs: np.ndarray,
        action: np.ndarray,
        next_obs: np.ndarray,
        reward: float,
        terminated: bool,
    ) -> None:
        """Store one transition (action squashed into [−1, 1])."""
        row = self.data[self.pos]
        row[self.obs_slice] = obs
        row[self.act_slice] = action
        row[self.next_obs_slice] = next_obs
        row[self.reward_col] = reward
        row[self.terminated_col] = terminated
        self.pos = (self.pos + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def add_batch(
        self,
        obs: np.ndarray,
        action: np.ndarray,
        next_obs: np.ndarray,
        reward: np.ndarray,
        terminated: np.ndarray,
    ) -> None:
        """Store N transitions: obs/next_obs (N, obs_dim), action (N, act_dim), reward/terminated (N,)."""
        n = len(obs)
        for name, arr, cols in (
            ("obs", obs, self.obs_dim),
            ("action", action, self.act_dim),
            ("next_obs", next_obs, self.obs_dim),
        ):
            if arr.shape != (n, cols):
                raise InvalidInputError(
                    f"transitions[{name!r}]: shape {arr.shape}, expected {(n, cols)}"
                )
        for name, arr in (("reward", reward), ("terminated", terminated)):
            if arr.shape != (n,):
                raise InvalidInputError(
                    f"transitions[{name!r}]: shape {arr.shape}, expected {(n,)}"
                )
        rows = np.concatenate(
            [obs, action, next_obs, reward[:, None], terminated[:, None]], axis=1
        ).astype(np.float32)
        if n > self.capacity:
            rows = rows[-self.capacity :]
            n = self.capacity
        idx = (self.pos + np.arange(n)) % self.capacity
        self.data[idx] = rows
        self.pos = int((self.pos + n) % self.capacity)
        self.size = min(self.size + n, self.capacity)

    def sample(self, rng: np.random.Generator) -> torch.Tensor:
        """A uniform mini-batch (with replacement), shape (batch_size, width).

        The returned tensor is a view of a reused array: it is overwritten by the next call.
        """
        idx = rng.integers(0, self.size, size=len(self._batch))
        np.take(self.data, idx, axis=0, out=self._batch)
        return self.batch_tensor

    def sample_recent(self, n: int, rng: np.random.Generator, recent: int | None = None):
        """``n`` rows drawn uniformly (with replacement) among the ``recent`` newest ones.

        Args:
            n: rows to draw.
            rng: the generator of the row indices.
            recent: how many of the newest transitions to draw from (default: all stored).

        Returns:
            ``(obs, action, next_obs, reward, terminated)`` float32 arrays (copies), shapes
            ``(n, obs_dim)``, ``(n, act_dim)``, ``(n, obs_dim)``, ``(n,)``, ``(n,)``.
        """
        if self.size == 0:
            raise InvalidInputError("ReplayBuffer.sample_recent: the buffer is empty")
        window = self.size if recent is None else min(int(recent), self.size)
        if window < 1 or n < 0:
            raise InvalidInputError(
                f"ReplayBuffer.sample_recent: n={n}, recent={recent} must be positive"
            )
        rows = self.data[(self.pos - 1 - rng.integers(window, size=n)) % self.capacity]
        return (
            rows[:, self.obs_slice],
            rows[:, self.act_slice],
            rows[:, self.next_obs_slice],
            rows[:, self.reward_col],
            rows[:, self.terminated_col],
        )

    @property
    def last_batch(self) -> np.ndarray:
        """The rows of the latest `sample` as numpy (the same memory as its returned tensor)."""
        return self._batch

    def state_dict(self) -> dict:
        """The filled rows and the write position (for checkpoints)."""
        return {
            "data": torch.from_numpy(self.data[: self.size].copy()),
            "pos": self.pos,
            "size": self.size,
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore what `state_dict` returned."""
        size = int(state["size"])
        data = state["data"].numpy()
        pos = state["pos"]
        if size > self.capacity or data.shape != (size, self.width):
            raise InvalidInputError(
                f"replay buffer state: shape {data.shape} does not fit capacity {self.capacity}"
                f" x width {self.width}"
            )
        if isinstance(pos, bool) or not isinstance(pos, int) or not 0 <= pos < self.capacity:
            raise InvalidInputError(
                f"replay buffer state: pos {pos!r} outside [0, {self.capacity})"
            )
        self.data[:size] = data
        self.pos, self.size = pos, size
