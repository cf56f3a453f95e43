"""Checkpoint layout of IRL-TP's training state (`IRLTP.state_dict`): its kind, version, keys,
and the fingerprint that ties a checkpoint to its expert transitions."""

from __future__ import annotations

import hashlib

import numpy as np

from irltp_lite.demos.transitions import Transitions

CHECKPOINT_KIND = "irltp"
"""`checkpoint.save_checkpoint` kind of `IRLTP.save_checkpoint` files."""
STATE_VERSION = 2
"""Layout version of `IRLTP.state_dict` (inside the checkpoint's own schema version); 2: nested
SAC config, SAC's public episode state, no success flags, likelihood selection."""

STATE_KEYS = frozenset(
    {
        "config",
        "goal_radius",
        "expert_sha256",
        "sac",
        "sac_episode",
        "recorder",
        "reward_net",
        "reward_optimizer",
        "history",
        "iteration",
        "converged",
        "selected_iteration",
        "bc_losses",
        "best",
    }
)
"""Keys every `IRLTP.state_dict` has."""


def transitions_sha256(tr: Transitions) -> str:
    """SHA-256 of the expert transitions' arrays (to check a resume uses the same experts)."""
    h = hashlib.sha256()
    for name in ("obs", "actions", "next_obs", "terminated", "episode", "t"):
        arr = np.ascontiguousarray(getattr(tr, name))
        h.update(f"{name}{arr.dtype}{arr.shape}".encode())
        h.update(arr.tobytes())
    return h.hexdigest()
