"""Gymnasium environments of UAV navigation on hex grids (IRL-TP §3.1, §4; DESIGN.md §4).

Importing this package registers, under the ``irltp_lite/`` namespace:

* ``irltp_lite/HexNav2D-v0``: one level, a pymunk disc UAV with thrust (`hexnav2d.HexNav2DEnv`);
* ``irltp_lite/HexNav3D-v0``: a point-mass UAV among hex prisms (`hexnav3d.HexNav3DEnv`);
* ``irltp_lite/HexNav3DDiscrete-v0``: the 8 hex moves (`hexnav3d.HexNav3DDiscreteEnv`).

Registration uses entry-point strings, so neither pymunk, matplotlib nor torch is imported here.
"""

from __future__ import annotations

import gymnasium

ENV_IDS = {
    "irltp_lite/HexNav2D-v0": "irltp_lite.envs.hexnav2d:HexNav2DEnv",
    "irltp_lite/HexNav3D-v0": "irltp_lite.envs.hexnav3d:HexNav3DEnv",
    "irltp_lite/HexNav3DDiscrete-v0": "irltp_lite.envs.hexnav3d:HexNav3DDiscreteEnv",
}


def register_envs() -> None:
    """Register the environments with gymnasium (idempotent)."""
    for env_id, entry_point in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point)


register_envs()

__all__ = ["ENV_IDS", "register_envs"]
