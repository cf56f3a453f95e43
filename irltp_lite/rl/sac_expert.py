"""IRL-TP's expert-based initialisation of a SAC agent: replay prefill and behaviour cloning.

Paper §3.3 and Alg. 1 line 3: the actor starts from the demonstrations (cloned by likelihood or
by the deterministic action), and their transitions seed the replay buffer. `SAC` inherits these
methods; they act on its own actor, buffer and RNG.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import torch

from irltp_lite.errors import InvalidInputError
from irltp_lite.rl.networks import squashed_gaussian_log_prob


class ExpertInitialisation:
    """Methods of `SAC` that use expert pairs (a mixin: `SAC` provides every attribute)."""

    def set_bc_data(self, obs, actions) -> None:
        """Expert pairs for the actor's behaviour-cloning term (`SACConfig.bc_weight`); actions in
        env units. Not saved with the agent: set them again after `load`."""
        x = np.asarray(obs, np.float32)
        a = self._normalise_actions(actions, "SAC.set_bc_data")
        if x.shape != (len(a), self.obs_dim) or not np.isfinite(x).all():
            raise InvalidInputError(
                f"SAC.set_bc_data: obs must be finite, shape {(len(a), self.obs_dim)}, got {x.shape}"
            )
        self._bc_data = (
            torch.as_tensor(x, device=self.device),
            torch.as_tensor(np.clip(a, -1.0, 1.0), device=self.device),
        )

    def _bc_loss(self, n: int) -> torch.Tensor:
        """Mean squared gap between the deterministic action and the expert's on ``n`` pairs."""
        obs, act = self._bc_data
        idx = torch.from_numpy(self._np_rng.integers(0, len(act), n)).to(self.device)
        mu, _ = self.actor(obs[idx])
        return (torch.tanh(mu) - act[idx]).square().sum(1).mean()

    def prefill(self, transitions: Mapping[str, np.ndarray]) -> int:
        """Store expert transitions in the replay buffer (IRL-TP's expert-based initialisation).

        Args:
            transitions: ``obs`` (N, obs_dim), ``action`` (N, act_dim) in env units, ``next_obs``
                (N, obs_dim), optional ``reward`` (N,) (required unless reward_fn is set) and
                ``terminated`` (N,) (default False).

        Returns:
            The number of transitions stored.
        """
        for key in ("obs", "action", "next_obs"):
            if key not in transitions:
                raise InvalidInputError(f"SAC.prefill: transitions lack {key!r}")
        obs = np.asarray(transitions["obs"], np.float32)
        n = len(obs)
        if "reward" not in transitions and self.reward_fn is None:
            raise InvalidInputError(
                "SAC.prefill: transitions lack 'reward' and no reward_fn is set"
            )
        reward = np.asarray(transitions.get("reward", np.zeros(n)), np.float32)
        terminated = np.asarray(transitions.get("terminated", np.zeros(n)), np.float32)
        action = self._normalise_actions(transitions["action"], "SAC.prefill")
        next_obs = np.asarray(transitions["next_obs"], np.float32)
        for name, arr in (("obs", obs), ("next_obs", next_obs), ("reward", reward)):
            if not np.isfinite(arr).all():
                raise InvalidInputError(f"SAC.prefill: transitions[{name!r}] has NaN or inf")
        self.buffer.add_batch(obs, np.clip(action, -1.0, 1.0), next_obs, reward, terminated)
        return n

    def _normalise_actions(self, actions, where: str) -> np.ndarray:
        a = np.asarray(actions, np.float32)
        if a.ndim != 2 or a.shape[1] != self.act_dim or not np.isfinite(a).all():
            raise InvalidInputError(
                f"{where}: actions must be finite, shape (N, {self.act_dim}), got {a.shape}"
            )
        return (a - self.action_center) / self.action_scale

    def pretrain_bc(
        self,
        obs,
        actions,
        epochs: int = 10,
        batch_size: int | None = None,
        lr: float | None = None,
        clip: float = 1e-6,
        objective: str = "nll",
    ) -> list[float]:
        """Behaviour-cloning pre-training of the actor on expert pairs: maximise log π(a_E | s_E)
        (``objective="nll"``) or fit the deterministic action, min ‖tanh(μ(s_E)) − a_E‖²
        (``"mse"``: what `predict` returns converges much faster than the full density).

        Expert actions are mapped to (−1, 1), clipped into [−1 + clip, 1 − clip] so that atanh is
        finite (atanh is fine here: these are given actions, not our own tanh samples). A fresh
        Adam optimiser is used; the critics and the training optimisers are untouched.

        Args:
            obs: (N, obs_dim) expert observations.
            actions: (N, act_dim) expert actions in env units.
            epochs: passes over the data (shuffled with the agent's RNG).
            batch_size: mini-batch size (default: config.batch_size).
            lr: Adam learning rate (default: config.lr).
            clip: margin keeping the squashed actions inside (−1, 1).
            objective: ``"nll"`` or ``"mse"``.

        Returns:
            The mean loss of each epoch.
        """
        if objective not in ("nll", "mse"):
            raise InvalidInputError(
                f"SAC.pretrain_bc: objective must be 'nll' or 'mse', got {objective!r}"
            )
        x = torch.as_tensor(np.asarray(obs, np.float32), device=self.device)
        a = np.clip(self._normalise_actions(actions, "SAC.pretrain_bc"), -1 + clip, 1 - clip)
        if x.shape != (len(a), self.obs_dim):
            raise InvalidInputError(
                f"SAC.pretrain_bc: obs shape {tuple(x.shape)}, expected {(len(a), self.obs_dim)}"
            )
        if not torch.isfinite(x).all():
            raise InvalidInputError("SAC.pretrain_bc: obs has NaN or inf entries")
        u = torch.as_tensor(np.arctanh(a), device=self.device)
        opt = torch.optim.Adam(self.actor.parameters(), lr or self.config.lr)
        bs, losses = batch_size or self.config.batch_size, []
        for _ in range(epochs):
            order = torch.from_numpy(self._np_rng.permutation(len(a))).to(self.device)
            total = 0.0
            for start in range(0, len(a), bs):
                idx = order[start : start + bs]
                mu, log_std = self.actor(x[idx])
                if objective == "mse":
                    loss = (torch.tanh(mu) - torch.tanh(u[idx])).square().sum(1).mean()
                else:
                    eps = (u[idx] - mu) / log_std.exp()
                    loss = -squashed_gaussian_log_prob(
                        u[idx], eps, log_std, self.log_scale_sum
                    ).mean()
                opt.zero_grad(set_to_none=True)
                loss.backward()
                opt.step()
                total += float(loss.detach()) * len(idx)
            if not math.isfinite(total):
                self._diverged("behaviour-cloning loss")
            losses.append(total / len(a))
        if self.device.type != "cpu":
            self._np_actor = [(w.copy(), b.copy()) for w, b in self.actor.numpy_weights()]
        return losses
