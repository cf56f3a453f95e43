"""The gust observer's inputs in the corridor observation, and IRL-TP's residual action."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from irltp_lite.demos.experts import generate_experts
from irltp_lite.demos.transitions import demo_env
from irltp_lite.envs.hexnav3d import OBSERVATION_NAMES, HexNav3DDiscreteEnv, HexNav3DEnv
from irltp_lite.errors import InvalidInputError
from irltp_lite.experiments.baselines.irltp_method import (
    GOAL_RADIUS,
    IRLTPConfig,
    PolicyCorridor,
    action_env,
    irltp_expert,
)
from irltp_lite.experiments.baselines.pursuit import (
    RESIDUAL_SCALE,
    PursuitMethod,
    ResidualPolicyMethod,
    ResidualPursuit,
    observed_pursuit,
    residual_command,
    residual_of,
)
from irltp_lite.experiments.evaluate import EvalConfig, eval_scenarios, scenario_env
from irltp_lite.irl.corridor import (
    CORRIDOR_FEATURE_NAMES,
    DYNAMICS_FEATURE_NAMES,
    CorridorObservation,
)

SHAPE = (6, 6, 4)


@pytest.fixture(scope="module")
def gusty_demos():
    return generate_experts(3, SHAPE, "medium", seed=3, progress=False, disturbance="gusty")


def test_observation_carries_last_command_and_measured_acceleration():
    env = CorridorObservation(HexNav3DEnv(SHAPE, "dense", disturbance="gusty"))
    check_env(env, skip_render_check=True)
    n = len(OBSERVATION_NAMES)
    assert env.observation_names == OBSERVATION_NAMES + DYNAMICS_FEATURE_NAMES + (
        CORRIDOR_FEATURE_NAMES
    )
    assert env.observation_space.shape == (n + 6 + 5,)
    obs, info = env.reset(seed=4)
    np.testing.assert_array_equal(obs[n : n + 6], 0.0)
    max_accel = env.unwrapped.params.max_accel
    v0 = np.asarray(info["velocity"])
    for action in ([0.5, -0.25, 0.1], [1.7, -3.0, 0.0]):
        obs, *_, info = env.step(np.asarray(action, dtype=np.float32))
        np.testing.assert_allclose(obs[n : n + 3], np.clip(action, -1, 1), atol=1e-7)
        dv = (np.asarray(info["velocity"]) - v0) / env.unwrapped.params.dt  # velocity change / dt
        np.testing.assert_allclose(obs[n + 3 : n + 6], dv / max_accel, atol=1e-5)
        v0 = np.asarray(info["velocity"])
    # the gust observer's measurement is recoverable from the observation alone (no lag here)
    obs, _ = env.reset(seed=4)
    assert obs[n : n + 6].tolist() == [0.0] * 6  # reset forgets the last episode
    # a discrete env has no command to report
    discrete = CorridorObservation(HexNav3DDiscreteEnv(SHAPE, "dense"))
    assert "command_x" not in discrete.observation_names
    assert discrete.observation_names[-5:] == CORRIDOR_FEATURE_NAMES


def test_residual_command_and_its_inverse():
    rng = np.random.default_rng(0)
    base = rng.uniform(-1, 1, (50, 3))
    commands = rng.uniform(-1, 1, (50, 3))
    residuals = residual_of(base, commands)
    assert np.abs(residuals).max() <= 1.0
    back = np.array([residual_command(b, r) for b, r in zip(base, residuals, strict=True)])
    np.testing.assert_allclose(back, commands, atol=1e-6)
    # zero residual: the controller's own command; the output stays in [-1, 1]
    np.testing.assert_allclose(residual_command(base[0], np.zeros(3)), base[0])
    assert residual_command(np.array([0.9, 0, 0]), np.array([1.0, 0, 0]))[0] == 1.0
    assert RESIDUAL_SCALE * 1.0 >= 2.0  # any command is reachable from any controller command


def test_zero_residual_flies_the_pursuit_row():
    cfg = EvalConfig(shape=SHAPE, density="dense", episodes=2, seed=1, disturbance="gusty")
    corridor = PolicyCorridor("shortest")
    pursuit = PursuitMethod("pursuit_shortest", "shortest")
    residual = ResidualPolicyMethod("r0", lambda obs: np.zeros(3), corridor.policy_env)
    for scenario in eval_scenarios(cfg):
        a, b = pursuit.episode(scenario, cfg), residual.episode(scenario, cfg)
        np.testing.assert_allclose(a.positions, b.positions)
        assert a.success == b.success
    # the training wrapper sends the same commands
    env = action_env(corridor.wrap(scenario_env(scenario, cfg)), "residual")
    assert isinstance(env, ResidualPursuit)
    assert env.observation_names[-5:] == CORRIDOR_FEATURE_NAMES
    obs, _ = env.reset(seed=scenario.seed)
    expected = observed_pursuit(env.env, obs)
    _, _, _, _, info = env.step(np.zeros(3, dtype=np.float32))
    np.testing.assert_allclose(info["command"], expected)


def test_residual_expert_transitions_replay_the_flights(gusty_demos):
    corridor = PolicyCorridor("shortest")
    direct = irltp_expert(gusty_demos, corridor)
    residual = irltp_expert(gusty_demos, corridor, "residual")
    np.testing.assert_array_equal(direct.obs, residual.obs)
    assert not np.allclose(direct.actions, residual.actions)
    # the residuals, flown on the controller, give back the expert's positions
    demo = next(d for d in gusty_demos if d.success)
    env = ResidualPursuit(corridor.wrap(demo_env(demo, goal_radius=GOAL_RADIUS)))
    env.reset(seed=max(demo.seed, 0))
    for t, r in enumerate(residual.actions[residual.episode == 0]):
        *_, info = env.step(r)
        np.testing.assert_allclose(info["position"], demo.positions[t + 1], atol=1e-4)


def test_action_is_validated():
    with pytest.raises(InvalidInputError, match="action"):
        IRLTPConfig(action="delta")
    assert IRLTPConfig().updated(action="residual").action == "residual"
