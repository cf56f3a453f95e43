"""IRL-TP (paper §3.4, Algorithm 1): deep MaxEnt reward learning alternated with SAC.

The package holds one concern a module: `config` (hyper-parameters, a nested `SACConfig`),
`reward` (μ's weighted rows, the bounded reward with absorbing states, the Eq. 10 objective),
`recorder` (the trajectory buffer D_π and env RNG snapshots), `selection` (held-out
demonstration likelihood), `state` (checkpoint layout) and `trainer` (the `IRLTP` loop).
"""

from irltp_lite.irl.irltp.config import (
    ACTIONS,
    SELECTIONS,
    TERMINALS,
    IRLTPConfig,
    config_from_dict,
    default_sac,
)
from irltp_lite.irl.irltp.recorder import TrajectoryRecorder, env_rng_states, set_env_rng_states
from irltp_lite.irl.irltp.reward import (
    STEP_SQUASH,
    Samples,
    ZeroReward,
    bounded,
    reward_loss,
    reward_values,
    weighted_samples,
)
from irltp_lite.irl.irltp.selection import demo_log_likelihood
from irltp_lite.irl.irltp.state import CHECKPOINT_KIND, STATE_VERSION, transitions_sha256
from irltp_lite.irl.irltp.trainer import IRLTP

__all__ = [
    "ACTIONS",
    "CHECKPOINT_KIND",
    "IRLTP",
    "SELECTIONS",
    "STATE_VERSION",
    "STEP_SQUASH",
    "TERMINALS",
    "IRLTPConfig",
    "Samples",
    "TrajectoryRecorder",
    "ZeroReward",
    "bounded",
    "config_from_dict",
    "default_sac",
    "demo_log_likelihood",
    "env_rng_states",
    "reward_loss",
    "reward_values",
    "set_env_rng_states",
    "transitions_sha256",
    "weighted_samples",
]
