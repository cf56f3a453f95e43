"""Old module paths of the flat layout, still importable: one table and a meta-path finder.

``import irltp_lite.demos`` (or ``from irltp_lite.planning import astar``) gives the module of the
new layout (here `irltp_lite.demos`, `irltp_lite.planning`) under the old name as well, with a
`DeprecationWarning` naming the new path; a submodule of a moved package follows its package
(``irltp_lite.experiments.baselines.X`` -> ``irltp_lite.experiments.baselines.X``). The old and the new name
are the same module object, so state and monkeypatching are shared.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from types import ModuleType

OLD_PATHS = {
    "ablations": "experiments.ablations",
    "augment": "demos.augment",
    "baselines": "experiments.baselines",
    "baselines.base": "experiments.baselines.base",
    "baselines.heuristic": "experiments.baselines.heuristic",
    "baselines.il": "experiments.baselines.il",
    "baselines.irltp_method": "experiments.baselines.irltp_method",
    "baselines.maxent": "experiments.baselines.maxent_method",
    "baselines.pursuit": "experiments.baselines.pursuit",
    "baselines.registry": "experiments.baselines.registry",
    "baselines.rl": "experiments.baselines.rl_methods",
    "baselines.rrt_rl": "experiments.baselines.rrt_rl",
    "checkpoint": "infra.checkpoint",
    "cliargs": "cli.args",
    "commands": "cli.commands",
    "commands.ablate": "cli.commands.ablate",
    "commands.bench": "cli.commands.bench",
    "commands.dataset": "cli.commands.dataset",
    "commands.demo": "cli.commands.demo",
    "commands.experts": "cli.commands.experts",
    "commands.irl": "cli.commands.irl",
    "commands.reproduce": "cli.commands.reproduce",
    "commands.sweep": "cli.commands.sweep",
    "commands.train": "cli.commands.train",
    "commands.view": "cli.commands.view",
    "envs.corridor": "irl.corridor",
    "evaluate": "experiments.evaluate",
    "experts": "demos",
    "features": "geo.features",
    "fileio": "infra.fileio",
    "hexgrid": "geo.hexgrid",
    "interop": "demos.interop",
    "mdp": "geo.mdp",
    "metrics": "experiments.metrics",
    "outlock": "infra.outlock",
    "paper": "experiments.paper",
    "planners": "planning",
    "planners_mip": "planning.mip",
    "planners_sampling": "planning.sampling",
    "provenance": "infra.provenance",
    "reproduce": "experiments.reproduce",
    "resources": "infra.resources",
    "reward_features": "irl.reward_features",
    "sweep": "experiments.sweep",
    "sweep.backends": "experiments.sweep.backends",
    "sweep.cells": "experiments.sweep.cells",
    "sweep.merge": "experiments.sweep.merge",
    "sweep.spec": "experiments.sweep.spec",
    "training_log": "infra.training_log",
    "transitions": "demos.transitions",
    "uav": "geo.uav",
    "world": "geo.world",
}
"""Old dotted path -> new, both relative to ``irltp_lite``."""


def new_path(fullname: str) -> str | None:
    """The new dotted path of an old one (``None``: not moved)."""
    parts = fullname.split(".")
    if parts[0] != "irltp_lite":
        return None
    for n in range(len(parts), 1, -1):
        old = ".".join(parts[1:n])
        if old in OLD_PATHS:
            return ".".join(["irltp_lite", OLD_PATHS[old], *parts[n:]])
    return None


class _AliasLoader(importlib.abc.Loader):
    """Hands out the already-importable new module instead of executing anything."""

    def __init__(self, target: str) -> None:
        self.target = target

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        warnings.warn(
            f"{spec.name} moved to {self.target}; import it from there",
            DeprecationWarning,
            stacklevel=2,
        )
        return importlib.import_module(self.target)

    def exec_module(self, module: ModuleType) -> None:
        """Nothing to run: the new module is already executed."""


class AliasFinder(importlib.abc.MetaPathFinder):
    """Finds old paths (`OLD_PATHS`) before the path finder could load a second copy."""

    def find_spec(self, fullname: str, path: object = None, target: object = None):  # noqa: ANN201
        new = new_path(fullname)
        if new is None or new == fullname:
            return None
        return importlib.machinery.ModuleSpec(fullname, _AliasLoader(new))


def install_aliases() -> None:
    """Put `AliasFinder` first on ``sys.meta_path`` (idempotent)."""
    if not any(isinstance(f, AliasFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, AliasFinder())
