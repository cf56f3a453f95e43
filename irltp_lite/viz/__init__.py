"""Visual tools for IRL-TP hex worlds: matplotlib maps, meshcat 3D scenes, ipywidgets explorers.

The colours follow the IRL-TP paper (Fig. 2): obstacles ("high-risk zones") red, free space
("potential zones") light blue, trajectories dark blue. Importing this package is light: matplotlib,
meshcat and ipywidgets load only when one of their names is first used.
"""

from __future__ import annotations

import importlib
from typing import Any

# public name -> submodule that defines it (loaded on first access, PEP 562)
_LAZY = {
    "COLORS": "mpl",
    "plot_level": "mpl",
    "plot_levels": "mpl",
    "plot_potential_map": "mpl",
    "plot_learning_curves": "mpl",
    "plot_metric_bars": "mpl",
    "moving_average": "mpl",
    "Scene": "meshcat",
    "MeshcatServer": "meshcat_server",
    "MeshcatServerError": "meshcat_server",
    "scenario_scene": "meshcat",
    "ScenarioExplorer": "widgets",
    "quick_experiment": "widgets",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module = importlib.import_module(f"{__name__}.{_LAZY[name]}")
        return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
