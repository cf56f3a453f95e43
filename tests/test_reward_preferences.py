"""Experts with preferences: the learned reward must recover what they trade off (issue 12).

Three experts plan on small dense 6×6×3 worlds with A* under their own cell cost: shortest
path (unit cost), one that keeps clearance from obstacles, one that prefers high altitude.
Tabular MaxEnt (`irl fit`'s settings) learns a reward from 40 training worlds of each; on 20
held-out worlds the most likely paths under that reward must show the preference (and the
shortest-path expert's must not), and the held-out likelihood must beat a one-parameter
step-cost MaxEnt policy for every expert.
"""

from __future__ import annotations

import numpy as np
import pytest

from irltp_lite.features import clearance
from irltp_lite.irl.cell_reward import CellCase, FitConfig
from irltp_lite.irl.fit import evaluate_fit
from irltp_lite.planners import astar, clearance_cost
from irltp_lite.world import HexWorld, make_scenario

SHAPE = (6, 6, 3)
KINDS = ("shortest", "clearance", "altitude")


def expert_cost(kind: str, world: HexWorld) -> np.ndarray | None:
    """The expert's A* cell penalty (added to the unit step cost)."""
    if kind == "clearance":  # 2 next to an obstacle, 1 at two cells, 0 from three cells on
        return clearance_cost(clearance(world, include_boundary=False), 3.0, 3.0)
    if kind == "altitude":  # 2 on the lowest level, 0 on the top one
        return 2.0 * (1.0 - world.all_cells()[:, 2] / (world.shape[2] - 1))
    return None


def expert_cases(kind: str, seeds: range) -> list[CellCase]:
    out = []
    for seed in seeds:
        sc = make_scenario(SHAPE, "dense", seed=seed)
        path = astar(sc.world, sc.start, sc.goal, cell_cost=expert_cost(kind, sc.world))
        out.append(CellCase(sc.world, sc.start, sc.goal, path.cells))
    return out


def mean_clearance(cases: list[CellCase], plans: list[np.ndarray]) -> float:
    return float(
        np.mean(
            [clearance(c.world, include_boundary=False)[c.world.index(p)].mean() for c, p in zip(cases, plans, strict=True)]
        )
    )


def mean_level(plans: list[np.ndarray]) -> float:
    return float(np.mean([p[:, 2].mean() for p in plans]))


@pytest.fixture(scope="module")
def fits() -> dict[str, dict]:
    out = {}
    for kind in KINDS:
        train, held_out = expert_cases(kind, range(40)), expert_cases(kind, range(1000, 1020))
        report, plans = evaluate_fit(train, held_out, FitConfig(method="tabular"))
        step, _ = evaluate_fit(train, held_out, FitConfig(method="step_cost"))
        out[kind] = dict(report=report, plans=plans, cases=held_out, step=step)
    return out


def test_clearance_expert_plans_keep_clearance(fits):
    shortest, careful = fits["shortest"], fits["clearance"]
    # the learned reward plans the expert's own held-out choices, not the shortest routes
    c_careful = mean_clearance(careful["cases"], careful["plans"])
    c_short = mean_clearance(shortest["cases"], shortest["plans"])
    assert c_careful >= c_short + 0.1, (c_careful, c_short)
    assert c_careful >= mean_clearance(careful["cases"], [c.path for c in careful["cases"]]) - 0.15


def test_altitude_expert_plans_fly_high(fits):
    high, short = mean_level(fits["altitude"]["plans"]), mean_level(fits["shortest"]["plans"])
    assert high >= short + 0.2, (high, short)
    w_high = fits["altitude"]["report"]["weights"]["altitude"]
    w_short = fits["shortest"]["report"]["weights"]["altitude"]
    assert w_high > w_short + 0.5, (w_high, w_short)  # readable from the weights, too


@pytest.mark.parametrize("kind", KINDS)
def test_named_features_beat_a_step_cost(fits, kind):
    tab = fits[kind]["report"]["eval"]["nll_per_step"]
    step = fits[kind]["step"]["eval"]["nll_per_step"]
    assert tab < 0.8 * step, (kind, tab, step)
    assert list(fits[kind]["step"]["weights"]) == ["step"]
