"""Tabular MaxEnt IRL (Ziebart et al. 2008/2010) as a navigation method (IRL-TP paper §2.3, §4).

One linear reward ``r(s, a) = φ(s, a) · θ`` over the hex-cell features of
`irltp_lite.irl.fit.case_features` is learnt from the expert cell paths of the training
scenarios (`irltp_lite.irl.maxent.maxent_irl`, one reward shared by all scenario MDPs). On each
evaluation scenario the soft-optimal (MaxEnt) policy of that reward is computed by soft value
iteration on the scenario's own MDP, its most likely move is followed from the start (a
cell path), and the path is flown by the experts' tracking controller.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from irltp_lite.baselines.base import TrainedMethod, TrainLog, TrainSetup
from irltp_lite.baselines.rl import CellPathMethod, max_moves_of
from irltp_lite.errors import InvalidInputError
from irltp_lite.evaluate import EvalConfig
from irltp_lite.experts import Demonstration
from irltp_lite.world import HexWorld, Scenario


class _Case(NamedTuple):
    """What `irl.fit` needs of a case: world, start, goal and the expert cell path."""

    world: HexWorld
    start: np.ndarray
    goal: np.ndarray
    path: np.ndarray


def soft_greedy_cells(
    world: HexWorld, start: np.ndarray, goal: np.ndarray, theta: np.ndarray, *, horizon: int
) -> tuple[np.ndarray, bool]:
    """Cells ``(K, 3)`` of the most likely moves of the MaxEnt policy of ``φ · θ`` from
    ``start`` (time-varying policy ``π_t(a|s)`` of a ``horizon``-step soft value iteration).

    Returns ``(cells, False)`` (invalid moves have zero probability, so none is taken); the
    path ends at the goal or after ``horizon`` moves.
    """
    from irltp_lite.irl.fit import case_features
    from irltp_lite.irl.maxent import soft_value_iteration
    from irltp_lite.mdp import TabularMDP

    case = _Case(world, np.asarray(start), np.asarray(goal), np.asarray(start)[None])
    table, index = case_features(case, "tabular")
    mdp = TabularMDP.from_world(world, goal, start=start, features=False)
    policy = soft_value_iteration(
        mdp, (table @ theta)[index], horizon=horizon, keep_q=False
    ).policy  # policy[t, s, a]
    s = int(world.index(np.asarray(start)))
    path = [s]
    for t in range(horizon):  # loop over time only
        if mdp.absorbing[s]:
            break
        s = int(mdp.next_state[s, int(np.argmax(policy[t, s]))])
        path.append(s)
    return world.cell(np.array(path)), False


def train_maxent(
    setup: TrainSetup,
    demos: Sequence[Demonstration],
    *,
    progress: bool = False,
    max_cases: int = 200,
    iterations: int = 60,
) -> TrainedMethod:
    """Learn the shared linear reward from (at most ``max_cases``) expert cell paths.

    The log holds no episodes: tabular MaxEnt learns from the demonstrations alone (no env
    interaction). Settings as ``irltp irl fit --method tabular`` (Adam, lr 0.2, L2 1e-2).

    Args:
        max_cases: training demonstrations used (the soft value iteration runs on all of their
            MDPs at once; cost grows linearly).
        iterations: gradient steps of MaxEnt IRL.
    """
    from irltp_lite.irl.fit import cases_problem
    from irltp_lite.irl.maxent import MaxEntConfig, maxent_irl

    t0 = time.perf_counter()
    cases = [_Case(d.world, d.start, d.goal, d.cells) for d in demos if len(d.cells) >= 2]
    cases = cases[:max_cases]
    if not cases:
        raise InvalidInputError("MaxEnt IRL needs demonstrations with at least one move")
    horizon = 2 * max(len(c.path) for c in cases)
    problem = cases_problem(cases, "tabular")
    cfg = MaxEntConfig(horizon=horizon, iterations=iterations, lr=0.2, l2=1e-2)
    result = maxent_irl(problem, config=cfg, progress=progress)
    theta = result.theta

    def plan(scenario: Scenario, cfg: EvalConfig) -> tuple[np.ndarray, bool]:
        h = max(horizon, max_moves_of(scenario))
        return soft_greedy_cells(scenario.world, scenario.start, scenario.goal, theta, horizon=h)

    log = TrainLog(seconds=time.perf_counter() - t0)
    method = CellPathMethod("maxent", plan, family="irl")
    method.result = result
    return TrainedMethod(method, log, None)
