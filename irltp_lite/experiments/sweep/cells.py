"""The registry of sweep cells, and built-in cells on the worlds of IRL-TP §4 (Eq. 15–16).

A cell is a plain function of keyword arguments (the grid and fixed values of a spec) returning a
mapping of metric name -> number (strings and booleans are kept in the result file but not
averaged). Cells must live in an importable module: workers (spawned processes, Ray tasks on other
nodes) import the module named at registration and look the cell up by name. The reproduction
harness registers its own cells the same way::

    @register_cell("reproduce")
    def reproduce_cell(method: str, density: str, seed: int, episodes: int = 200) -> dict: ...

A spec names a cell by its registered name, or, when its reader allows imports
(``irltp sweep --allow-import``), as ``"package.module:name"`` to import the module that
registers it first.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
import torch

from irltp_lite.errors import InvalidInputError
from irltp_lite.geo.world import bfs_distances, make_scenario

__all__ = [
    "bfs_load",
    "cell_module",
    "get_cell",
    "register_cell",
    "registered_cells",
    "scenario_stats",
    "thread_probe",
]

CellFunc = TypeVar("CellFunc", bound=Callable[..., Any])
_REGISTRY: dict[str, Callable[..., Any]] = {}


def register_cell(name: str) -> Callable[[CellFunc], CellFunc]:
    """Decorator registering a cell function under ``name`` (re-registering the same function,
    e.g. after a module reload, is allowed; another function under a taken name is not)."""

    def decorate(func: CellFunc) -> CellFunc:
        old = _REGISTRY.get(name)
        if old is not None and (old.__module__, old.__qualname__) != (
            func.__module__,
            func.__qualname__,
        ):
            raise InvalidInputError(
                f"cell name {name!r} already registered by {old.__module__}.{old.__qualname__}"
            )
        _REGISTRY[name] = func
        return func

    return decorate


def get_cell(name: str, module: str | None = None) -> Callable[..., Any]:
    """The cell function registered as ``name``, importing ``module`` first when given.

    ``name`` may also read ``"package.module:name"``: the module is imported (registering its
    cells) before the look-up, so a spec can use cells of modules nothing else imports.

    Raises:
        InvalidInputError: no cell of that name, or its module cannot be imported.
    """
    if ":" in name:
        module, name = name.rsplit(":", 1)
    if module is not None and name not in _REGISTRY:
        try:
            importlib.import_module(module)
        except ImportError as err:
            raise InvalidInputError(f"cannot import cell module {module!r}: {err}") from err
    if name not in _REGISTRY:
        raise InvalidInputError(
            f"unknown cell {name!r}; registered: {', '.join(registered_cells())}"
        )
    return _REGISTRY[name]


def cell_module(name: str) -> str:
    """The module a worker must import to find cell ``name`` (or ``"module:name"``, whose module
    the driver has imported already)."""
    return get_cell(name.rpartition(":")[2]).__module__


def registered_cells() -> list[str]:
    """Names of every registered cell, sorted."""
    return sorted(_REGISTRY)


@register_cell("scenario_stats")
def scenario_stats(shape: list[int], density: str | float, seed: int) -> dict[str, float]:
    """Generate a scenario (Eq. 15–16 obstacles, solvable start/goal) and measure it.

    Returns:
        ``obstacle_fraction`` (occupied share of the cells), ``bfs_distance`` (unit-move
        start-goal graph distance over the 8 moves), ``reachable_fraction`` (share of free
        cells connected to the start).
    """

    scenario = make_scenario(tuple(shape), density, seed)
    world = scenario.world
    dist = bfs_distances(world, scenario.start)
    n_free = int((~world.occupancy).sum())
    return {
        "obstacle_fraction": float(world.occupancy.mean()),
        "bfs_distance": int(dist[world.index(scenario.goal)]),
        "reachable_fraction": float((dist >= 0).sum() / n_free),
    }


@register_cell("bfs_load")
def bfs_load(
    shape: list[int], density: str | float, seed: int, n_sources: int = 40
) -> dict[str, float]:
    """CPU-bound cell for benchmarks: BFS from ``n_sources`` free cells of one large world.

    Deterministic in ``seed``; costs about ``n_sources`` times one full-world BFS (no sleeping,
    so wall time measures compute). Returns the mean and max finite BFS distance over all sources
    and the mean reachable share.
    """

    rng = np.random.default_rng(seed)
    world = make_scenario(tuple(shape), density, seed).world
    free = np.flatnonzero(~world.occupancy.reshape(-1))
    sources = rng.choice(free, size=min(n_sources, free.size), replace=False)
    total, count, longest, reach = 0, 0, 0, 0.0
    for src in sources:  # one BFS per source; each BFS is vectorised over its frontier
        dist = bfs_distances(world, int(src))
        finite = dist[dist >= 0]
        total, count = total + int(finite.sum()), count + finite.size
        longest = max(longest, int(finite.max()))
        reach += finite.size / free.size
    return {
        "mean_distance": total / count,
        "max_distance": longest,
        "reachable_fraction": reach / len(sources),
    }


@register_cell("thread_probe")
def thread_probe(seed: int = 0) -> dict[str, Any]:
    """Report the thread limits a worker runs a cell under (``OMP_NUM_THREADS``, torch threads).

    ``seed`` is unused; it lets a grid hold several probes. ``pid`` is a string (not averaged).
    """

    return {
        "omp_num_threads": int(os.environ.get("OMP_NUM_THREADS", "0")),
        "torch_threads": torch.get_num_threads(),
        "pid": str(os.getpid()),
    }
