"""The residual-action rows (``<method>_residual``): every continuous learner can act as IRL-TP
does, ``clip(pursuit(obs) + 2 r)`` on its own (shortest) corridor, and at ``r = 0`` that is the
``pursuit_shortest`` row, the no-learning row it must beat."""

import numpy as np
import pytest
import torch

from irltp_lite.demos.experts import generate_experts
from irltp_lite.demos.transitions import demo_env
from irltp_lite.errors import InvalidInputError
from irltp_lite.experiments.baselines.base import corridor_of
from irltp_lite.experiments.baselines.il import expert_pairs
from irltp_lite.experiments.baselines.irltp_method import demonstrated_corridor
from irltp_lite.experiments.baselines.pursuit import (
    ResidualPolicyMethod,
    observed_pursuit,
    residual_command,
)
from irltp_lite.experiments.baselines.registry import METHODS, RESIDUAL_OF
from irltp_lite.experiments.baselines.rl_methods import (
    ACTIONS,
    method_name,
    observation_wrapper,
    policy_method,
)
from irltp_lite.experiments.evaluate import EvalConfig, evaluate

CFG = EvalConfig(shape=(6, 6, 4), density="simple", episodes=4, seed=0, disturbance="gusty")


def test_every_continuous_learner_has_a_residual_row():
    for name in RESIDUAL_OF:
        spec, residual = METHODS[name], METHODS[f"{name}_residual"]
        assert residual.target == spec.target and residual.uses_demos == spec.uses_demos
        assert residual.family == spec.family and residual.tables == ()
        assert dict(residual.options) == {"action": "residual"} and spec.options == ()
        assert residual.label.startswith(spec.label)
    assert ACTIONS == ("direct", "residual")
    assert (
        method_name("sac", "direct") == "sac" and method_name("sac", "residual") == "sac_residual"
    )
    with pytest.raises(InvalidInputError, match="'steer'"):
        method_name("sac", "steer")


def test_a_zero_residual_flies_exactly_the_pursuit_shortest_row(tiny_setup):
    zero = policy_method("zero", lambda obs: np.zeros(3), "rl", "residual")
    assert isinstance(zero, ResidualPolicyMethod)
    pursuit = METHODS["pursuit_shortest"].train(tiny_setup).method
    ours, theirs = evaluate(zero, CFG)[0], evaluate(pursuit, CFG)[0]
    for a, b in zip(ours, theirs, strict=True):
        np.testing.assert_allclose(a.positions, b.positions)
        assert a.success == b.success


def test_imitation_expert_pairs_are_replayed_on_the_route_each_learner_needs():
    """BC's pairs (``replay="demonstrated"``) replay each flight along the route the expert flew,
    to 1 m of the goal, as IRL-TP does; the discriminators' pairs (``"policy"``) along the
    policy's own shortest corridor. The residual form gives back the expert's commands."""
    demos = generate_experts(3, (6, 6, 4), "dense", 1, progress=False, disturbance="gusty")
    first = next(d for d in demos if d.success)  # episode 0 of the pairs
    seed = max(first.seed, 0)
    for replay, env in (
        ("demonstrated", demonstrated_corridor(first).wrap(demo_env(first, goal_radius=1.0))),
        ("policy", observation_wrapper(demo_env(first, goal_radius=1.0))),
    ):
        residual = expert_pairs(demos, "residual", replay)
        rows = residual.episode == 0
        assert rows.sum() == len(first.actions)  # the whole flight, to 1 m of the goal
        obs, _ = env.reset(seed=seed)
        for obs_t, r, command in zip(
            residual.obs[rows], residual.actions[rows], first.actions, strict=True
        ):
            np.testing.assert_allclose(obs_t, obs, atol=1e-5)
            sent = residual_command(observed_pursuit(env, obs), r)
            np.testing.assert_allclose(sent, command, atol=1e-5)
            obs, *_ = env.step(command)
    direct = expert_pairs(demos, replay="demonstrated")
    np.testing.assert_allclose(direct.actions[direct.episode == 0], first.actions, atol=1e-6)
    residual = expert_pairs(demos, "residual", "demonstrated")  # same states, other actions
    np.testing.assert_allclose(direct.obs[direct.episode == 0], residual.obs[residual.episode == 0])
    shortest = expert_pairs(demos)  # direct, the policy's corridor, to 2.5 m: a shorter replay
    assert (shortest.episode == 0).sum() < len(first.actions)
    n = (shortest.episode == 0).sum()  # the same flight seen on another route
    assert np.abs(shortest.obs[:n] - direct.obs[:n]).max() > 0.1
    np.testing.assert_allclose(shortest.actions[:n], direct.actions[:n], atol=1e-6)
    with pytest.raises(InvalidInputError, match="steer"):
        expert_pairs(demos, "steer")
    with pytest.raises(InvalidInputError, match="replay"):
        expert_pairs(demos, replay="learned")


@pytest.mark.parametrize("name", ["sac_residual", "ppo_residual", "bc_residual", "gail_residual"])
def test_residual_rows_train_and_fly_on_the_pursuit_controller(tiny_setup, name):
    torch.set_num_threads(1)
    demos = generate_experts(
        tiny_setup.n_scenarios, tiny_setup.shape, tiny_setup.density, 0, progress=False
    )
    tm = METHODS[name].train(tiny_setup, demos if METHODS[name].uses_demos else None)
    assert tm.method.name == name and isinstance(tm.method, ResidualPolicyMethod)
    assert corridor_of(tm) == "shortest"
    assert tm.log.env_steps > 0 and tm.log.episodes == len(tm.log.steps_at_end)
    episodes, _ = evaluate(tm.method, EvalConfig(shape=tiny_setup.shape, episodes=2, seed=0))
    assert len(episodes) == 2
