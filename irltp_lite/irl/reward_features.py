"""The reward-feature map φ(s, a) over hex cells and moves (IRL-TP §3.2), shared by every IRL user.

One named map serves tabular MaxEnt (a linear reward ``r(s, a) = φ(s, a) · θ``), deep MaxEnt
(an MLP on `deep_inputs`), the ``maxent`` baseline and the corridor planner of
`irltp_lite.irl.reward_planner`. The columns express what experts trade off:

* **where the move leads** (features of the successor cell s', normalised as in
  `features.cell_features`): ``clearance`` and ``risk`` from obstacles, ``edge`` (s' touches
  the grid's boundary), ``density_1``, ``density_2`` (local obstacle density) and ``altitude``;
* **the goal**: ``goal_alignment`` (cosine between a planar move and the planar bearing to the
  goal; 0 for vertical moves) and ``bearing_change`` (angle between the goal bearings seen from
  s and from s', / π);
* **the move type**: ``move_<name>`` one-hot over `hexgrid.MOVE_NAMES` (``move_up`` and
  ``move_down`` are the level changes; their sum is the step cost);
* **shortest-path and tie-break features** (`mdp.hex_goal_features`): one-hot of the change of
  the obstacle-aware (BFS) and of the hex distance to the goal (−1, 0, +1), and the 64 products
  ``opt_<a>_with_<b>`` = [a is optimal] × [b is optimal] (a move is optimal when it shortens the
  BFS distance), which express a move-priority tie-break among shortest paths.

Moves that are never taken (invalid, or out of the goal, which absorbs) have all-zero rows.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from typing import NamedTuple

import numpy as np

from irltp_lite.errors import InvalidInputError
from irltp_lite.geo.features import CELL_FEATURE_NAMES, CLEARANCE_CAP, cell_features, clearance
from irltp_lite.geo.hexgrid import MOVE_NAMES
from irltp_lite.geo.mdp import hex_goal_features
from irltp_lite.geo.world import HexWorld
from irltp_lite.irl.deep import state_action_inputs

# Features of the successor cell that enter φ(s, a): clearance and risk from obstacles only
# (as the `cell_features` columns of those names, with the grid's edge not counted as blocked),
# ``edge`` = 1 on a cell touching the grid's boundary (its `cell_features` clearance is 1),
# then the `cell_features` columns density_1, density_2 and altitude.
NEXT_CELL_FEATURES: tuple[str, ...] = (
    "clearance",
    "risk",
    "edge",
    "density_1",
    "density_2",
    "altitude",
)
_FROM_CELL_FEATURES = ("density_1", "density_2", "altitude")
GOAL_FEATURES: tuple[str, ...] = ("goal_alignment", "bearing_change")
MOVE_FEATURES: tuple[str, ...] = tuple(f"move_{m}" for m in MOVE_NAMES)
_STEPS = (-1, 0, 1)
SHORTEST_PATH_FEATURES: tuple[str, ...] = (
    tuple(f"bfs_change_{k:+d}" for k in _STEPS)
    + tuple(f"hex_change_{k:+d}" for k in _STEPS)
    + tuple(f"opt_{a}_with_{b}" for a in MOVE_NAMES for b in MOVE_NAMES)
)
REWARD_FEATURE_NAMES: tuple[str, ...] = (
    NEXT_CELL_FEATURES + GOAL_FEATURES + MOVE_FEATURES + SHORTEST_PATH_FEATURES
)
"""Columns of `reward_features`, in order (86)."""

FEATURE_GROUPS: dict[str, tuple[str, ...]] = {
    "all": REWARD_FEATURE_NAMES,
    "shortest_path": MOVE_FEATURES + SHORTEST_PATH_FEATURES,
    "no_clearance": tuple(n for n in REWARD_FEATURE_NAMES if n not in ("clearance", "risk")),
}
"""Subsets of `REWARD_FEATURE_NAMES` a tabular fit may be restricted to: ``all``,
``shortest_path`` (the move type and the shortest-path / tie-break features only), or
``no_clearance`` (all but ``clearance`` and ``risk``: the reward-feature ablation)."""

STEP_COST_FEATURE_NAMES: tuple[str, ...] = ("step",)
"""The one-parameter baseline: 1 for every move (a learned step cost, nothing else)."""

# φ(s) columns of `hex_goal_features` the deep reward sees: bias, BFS and hex distance, level,
# the signs of the goal offset and the optimal-move mask (discrete, so few distinct rows).
DEEP_STATE_COLUMNS = (0, 1, 2, 3, 9, 10, 11, 12, *range(13, 21))


class CellMoveFeatures(NamedTuple):
    """Everything a reward on one world needs: ``used (S, A)`` moves ever taken, φ(s, a)
    ``(S, A, G)`` (zero where not used) and the names of its ``G`` columns."""

    used: np.ndarray
    features: np.ndarray
    names: tuple[str, ...]


def used_moves(world: HexWorld, goal: np.ndarray) -> np.ndarray:
    """``(S, A)`` bool: valid moves out of every cell but the (absorbing) goal."""
    used = world.neighbor_table >= 0
    used[int(world.index(np.asarray(goal, dtype=np.int64).reshape(3)))] = False
    return used


def _next_cell_and_goal_columns(world: HexWorld, goal: np.ndarray) -> np.ndarray:
    """``(S, A, 8)``: `NEXT_CELL_FEATURES` of the successor, then `GOAL_FEATURES`."""
    table = world.neighbor_table
    safe = np.where(table >= 0, table, np.arange(world.n_cells)[:, None])
    cells_phi = cell_features(world, goal)
    clear = clearance(world, include_boundary=False)
    per_cell = np.column_stack(
        [
            np.minimum(clear, CLEARANCE_CAP) / CLEARANCE_CAP,
            np.exp(1.0 - np.maximum(clear, 1)),
            cells_phi[:, CELL_FEATURE_NAMES.index("clearance")] <= 1.0 / CLEARANCE_CAP,
            cells_phi[:, [CELL_FEATURE_NAMES.index(n) for n in _FROM_CELL_FEATURES]],
        ]
    )
    nxt = per_cell[safe]  # (S, A, 6)
    sin, cos = (
        cells_phi[:, CELL_FEATURE_NAMES.index(n)] for n in ("goal_bearing_sin", "goal_bearing_cos")
    )
    centres = world.layout.cell_to_point(world.all_cells())[:, :2]
    move = centres[safe] - centres[:, None, :]  # (S, A, 2) planar displacement
    norm = np.linalg.norm(move, axis=2)
    unit = move / np.where(norm > 1e-9, norm, 1.0)[..., None]
    alignment = np.where(
        norm > 1e-9, unit[..., 0] * cos[:, None] + unit[..., 1] * sin[:, None], 0.0
    )
    # angle between the goal bearing at s and at s' (0 when either sits above/below the goal)
    dot = cos[:, None] * cos[safe] + sin[:, None] * sin[safe]
    has = (np.hypot(sin, cos) > 0)[:, None] & (np.hypot(sin, cos) > 0)[safe]
    change = np.where(has, np.arccos(np.clip(dot, -1.0, 1.0)) / np.pi, 0.0)
    return np.concatenate([nxt, alignment[..., None], change[..., None]], axis=2)


def reward_features(world: HexWorld, goal: np.ndarray) -> CellMoveFeatures:
    """φ(s, a) of every cell and move of ``world`` towards ``goal``: columns `REWARD_FEATURE_NAMES`.

    Args:
        world: a `irltp_lite.geo.world.HexWorld`.
        goal: goal cell ``(3,)`` (col, row, level); it absorbs, so its moves are unused.
    """
    goal = np.asarray(goal, dtype=np.int64).reshape(3)
    if not world.is_free(goal):
        raise InvalidInputError(f"goal cell {goal.tolist()} is outside the grid or an obstacle")
    _, _, sa, _ = hex_goal_features(world, goal)  # move one-hot (8), changes (6), pairs (64)
    x = np.concatenate([_next_cell_and_goal_columns(world, goal), sa], axis=2)
    used = used_moves(world, goal)
    return CellMoveFeatures(used, np.where(used[..., None], x, 0.0), REWARD_FEATURE_NAMES)


def step_cost_features(world: HexWorld, goal: np.ndarray) -> CellMoveFeatures:
    """The single feature ``step`` = 1 on every used move (the one-parameter baseline)."""
    used = used_moves(world, goal)
    return CellMoveFeatures(used, used[..., None].astype(np.float64), STEP_COST_FEATURE_NAMES)


def deep_inputs(world: HexWorld, goal: np.ndarray) -> CellMoveFeatures:
    """Inputs of the deep reward ``r_θ(φ(s), a)``: ``(S, A, 38)``, zero where not used.

    16 goal-relative state features (`DEEP_STATE_COLUMNS` of `mdp.hex_goal_features`), the move
    one-hot, the BFS and hex distance-change one-hots, then the successor-cell and goal
    features of `reward_features` (the network learns the move × optimal-move interactions).
    """

    goal = np.asarray(goal, dtype=np.int64).reshape(3)
    state, state_names, sa, _ = hex_goal_features(world, goal)
    x = np.concatenate(
        [
            state_action_inputs(state[:, DEEP_STATE_COLUMNS], sa.shape[1], sa[:, :, 8:14]),
            _next_cell_and_goal_columns(world, goal),
        ],
        axis=2,
    )
    names = (
        tuple(state_names[c] for c in DEEP_STATE_COLUMNS)
        + MOVE_FEATURES
        + SHORTEST_PATH_FEATURES[:6]
        + NEXT_CELL_FEATURES
        + GOAL_FEATURES
    )
    used = used_moves(world, goal)
    return CellMoveFeatures(used, np.where(used[..., None], x, 0.0), names)


def deep_feature_groups() -> dict[str, tuple[str, ...]]:
    """Nested prefixes of `feature_names("deep")` a deep fit may be restricted to: ``all``, or
    ``shortest_path`` (the 30 goal-relative, move and distance-change inputs, without the
    successor-cell and goal features)."""
    names = feature_names("deep")
    return {
        "all": names,
        "shortest_path": names[: len(names) - len(NEXT_CELL_FEATURES + GOAL_FEATURES)],
    }


FEATURE_SETS = {"tabular": reward_features, "deep": deep_inputs, "step_cost": step_cost_features}
"""Feature map of each fitting method of `irltp_lite.irl.fit`."""


def feature_map(method: str) -> Callable[[HexWorld, np.ndarray], CellMoveFeatures]:
    """The feature function of ``method`` (``"tabular"``, ``"deep"`` or ``"step_cost"``)."""
    if method not in FEATURE_SETS:
        raise InvalidInputError(f"unknown method {method!r}; use one of {tuple(FEATURE_SETS)}")
    return FEATURE_SETS[method]


@cache
def feature_names(method: str) -> tuple[str, ...]:
    """Column names of ``method``'s feature map (read off a two-cell world)."""
    world = HexWorld.empty((2, 1, 1))
    return feature_map(method)(world, np.zeros(3, dtype=np.int64)).names
