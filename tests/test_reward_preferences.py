"""Experts with preferences: the learned reward must recover what they trade off (issue 12).

Three experts (`irl.preference_experts`) plan on small dense 6×6×3 worlds with A* under their
own cell cost: shortest path (unit cost), one that keeps clearance from obstacles, one that
prefers high altitude.
Tabular MaxEnt (`irl fit`'s settings) learns a reward from 40 training worlds of each; on 20
held-out worlds the most likely paths under that reward must show the preference (and the
shortest-path expert's must not), and the held-out likelihood must beat a one-parameter
step-cost MaxEnt policy for every expert.
"""

from __future__ import annotations

import pytest

from irltp_lite.irl.cell_reward import FitConfig
from irltp_lite.irl.fit import evaluate_fit
from irltp_lite.irl.preference_experts import (
    PREFERENCES,
    mean_clearance,
    mean_level,
    preference_cases,
)


@pytest.fixture(scope="module")
def fits() -> dict[str, dict]:
    out = {}
    for kind in PREFERENCES:
        train, held_out = (
            preference_cases(kind, range(40)),
            preference_cases(kind, range(1000, 1020)),
        )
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


@pytest.mark.parametrize("kind", PREFERENCES)
def test_named_features_beat_a_step_cost(fits, kind):
    tab = fits[kind]["report"]["eval"]["nll_per_step"]
    step = fits[kind]["step"]["eval"]["nll_per_step"]
    assert tab < 0.8 * step, (kind, tab, step)
    assert list(fits[kind]["step"]["weights"]) == ["step"]
