"""IRL-TP's ``expert_corridor``: the expert's flights replayed along their own flown route."""

from __future__ import annotations

import numpy as np
import pytest

from irltp_lite.demos.experts import generate_experts
from irltp_lite.demos.transitions import demo_env
from irltp_lite.errors import InvalidInputError
from irltp_lite.experiments.baselines.irltp_method import (
    GOAL_RADIUS,
    IRLTPConfig,
    PolicyCorridor,
    demonstrated_corridor,
    irltp_expert,
)
from irltp_lite.experiments.baselines.pursuit import ResidualPursuit
from irltp_lite.irl.corridor import Corridor

SHAPE = (6, 6, 4)


@pytest.fixture(scope="module")
def gusty_demos():
    demos = generate_experts(3, SHAPE, "dense", seed=1, progress=False, disturbance="gusty")
    assert any(d.success for d in demos)
    return demos


def test_demonstrated_corridor_is_the_flown_route(gusty_demos):
    demo = next(d for d in gusty_demos if d.success)
    env = demonstrated_corridor(demo).wrap(demo_env(demo, goal_radius=GOAL_RADIUS))
    _, info = env.reset(seed=max(demo.seed, 0))
    np.testing.assert_allclose(env.corridor.points, Corridor(demo.waypoints).points)
    assert info["corridor_length"] == pytest.approx(Corridor(demo.waypoints).length)


def test_replay_along_the_demonstrated_route(gusty_demos):
    shortest = PolicyCorridor("shortest")
    policy = irltp_expert(gusty_demos, shortest, "residual")
    own = irltp_expert(gusty_demos, shortest, "residual", "demonstrated")
    # same flights, same inner observation; only the corridor features differ
    np.testing.assert_array_equal(policy.obs[:, :-5], own.obs[:, :-5])
    # the expert tracks its own route: far closer to it than to the shortest one, and its
    # commands differ less from the controller's along it
    dist_own, dist_policy = own.obs[:, -2].mean(), policy.obs[:, -2].mean()
    assert dist_own < 0.5 * dist_policy
    assert np.abs(own.actions).mean() < np.abs(policy.actions).mean()
    # the residuals, flown on the controller along that route, give back the expert's flight
    demo = next(d for d in gusty_demos if d.success)
    env = ResidualPursuit(demonstrated_corridor(demo).wrap(demo_env(demo, goal_radius=GOAL_RADIUS)))
    env.reset(seed=max(demo.seed, 0))
    for t, r in enumerate(own.actions[own.episode == 0]):
        *_, info = env.step(r)
        np.testing.assert_allclose(info["position"], demo.positions[t + 1], atol=1e-4)


def test_expert_corridor_is_validated():
    assert IRLTPConfig().expert_corridor == "demonstrated"
    assert IRLTPConfig().updated(expert_corridor="policy").expert_corridor == "policy"
    with pytest.raises(InvalidInputError, match="expert_corridor"):
        IRLTPConfig(expert_corridor="oracle")
