"""Gymnasium environments of UAV navigation on hex grids (IRL-TP §3.1, §4; docs/architecture.md).

Importing this package registers, under the ``irltp_lite/`` namespace:

* ``irltp_lite/HexNav2D-v0``: one level, a pymunk disc UAV with thrust (`hexnav2d.HexNav2DEnv`);
* ``irltp_lite/HexNav3D-v0``: a point-mass UAV among hex prisms (`hexnav3d.HexNav3DEnv`);
* ``irltp_lite/HexNav3DDiscrete-v0``: the 8 hex moves (`hexnav3d.HexNav3DDiscreteEnv`).

Registration uses entry-point strings, so neither pymunk, matplotlib nor torch is imported here.
Each spec carries ``max_episode_steps`` (the env's default ``max_steps``), so ``gym.make`` adds
gymnasium's ``TimeLimit``; pass ``max_episode_steps=`` with a larger ``max_steps``. Gymnasium 1.x
has no plug-in entry points, so a fresh process names the module in the id instead of importing
it: ``gym.make("irltp_lite.envs:irltp_lite/HexNav3D-v0")`` (see `MAKE_IDS`).
"""

from __future__ import annotations

import gymnasium

ENV_IDS = {
    "irltp_lite/HexNav2D-v0": "irltp_lite.envs.hexnav2d:HexNav2DEnv",
    "irltp_lite/HexNav3D-v0": "irltp_lite.envs.hexnav3d:HexNav3DEnv",
    "irltp_lite/HexNav3DDiscrete-v0": "irltp_lite.envs.hexnav3d:HexNav3DDiscreteEnv",
}
# The envs' default max_steps, also their specs' max_episode_steps.
MAX_EPISODE_STEPS = {
    "irltp_lite/HexNav2D-v0": 500,
    "irltp_lite/HexNav3D-v0": 500,
    "irltp_lite/HexNav3DDiscrete-v0": 100,
}
# Ids that gym.make resolves in a process that has not imported irltp_lite.
MAKE_IDS = tuple(f"{__name__}:{env_id}" for env_id in ENV_IDS)


def register_envs() -> None:
    """Register the environments with gymnasium (idempotent)."""
    for env_id, entry_point in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id,
                entry_point=entry_point,
                max_episode_steps=MAX_EPISODE_STEPS[env_id],
            )


register_envs()

__all__ = ["ENV_IDS", "MAKE_IDS", "MAX_EPISODE_STEPS", "register_envs"]
