"""Reinforcement learning for IRL-TP: a minimal SAC (paper §3.3) and its replay buffer.

Importing this package imports torch.
"""

from irltp_lite.rl.buffer import ReplayBuffer
from irltp_lite.rl.config import SACConfig
from irltp_lite.rl.losses import polyak_update, soft_bellman_target
from irltp_lite.rl.sac import SAC, TrainingInfo

__all__ = [
    "SAC",
    "ReplayBuffer",
    "SACConfig",
    "TrainingInfo",
    "polyak_update",
    "soft_bellman_target",
]
