"""RRT-RL's hop controller learns: it flies free-space hops that a random controller does not,
and RRT-RL end to end beats a random policy on held-out 6×6×4 ``simple`` scenarios. The parts
it is built from (axis symmetries, symmetry copies, the control period) are checked on values."""

import numpy as np
import pytest
import torch

from irltp_lite.errors import InvalidInputError
from irltp_lite.experiments.baselines.base import TrainLog, TrainSetup, train_env
from irltp_lite.experiments.baselines.rrt_rl import (
    AXIS_SYMMETRIES,
    CONTROL_PERIOD,
    ActionRepeat,
    HeldAction,
    HopObservation,
    HopSymmetry,
    astar_planner,
    train_rrt_rl,
    transform_hop,
)
from irltp_lite.experiments.evaluate import (
    EvalConfig,
    PolicyMethod,
    eval_scenarios,
    evaluate,
    scenario_env,
)
from irltp_lite.geo.uav import UAVParams, step_point_mass

SHAPE = (6, 6, 4)
E2E = EvalConfig(shape=SHAPE, density="simple", episodes=40, seed=0)
FREE = EvalConfig(shape=SHAPE, density=0.0, episodes=15, seed=0)  # free-space hop chains
MARGIN = 0.2  # success-rate points above the random policy's


def _toward(obs: np.ndarray) -> np.ndarray:
    """A proportional hop controller on a `HopObservation` observation."""
    return np.clip(4.0 * obs[:3] - obs[3:6], -1.0, 1.0)


def test_axis_symmetries_are_the_48_signed_permutations_and_commute_with_the_dynamics():
    m = AXIS_SYMMETRIES.astype(np.float64)
    assert m.shape == (48, 3, 3)
    assert len({tuple(x.ravel()) for x in m}) == 48
    np.testing.assert_allclose(np.einsum("nij,nkj->nik", m, m), np.broadcast_to(np.eye(3), m.shape))
    rng = np.random.default_rng(0)
    params = UAVParams()
    p, v, a = (
        rng.normal(size=(3, 48, 3)) * np.array([10.0, 4.0, 1.5])[:, None, None]
    )  # |a| > 1: clipping too
    p1, v1, _ = step_point_mass(p, v, a, params)
    mp = np.einsum("nij,nj->ni", m, p)
    mv, ma = np.einsum("nij,nj->ni", m, v), np.einsum("nij,nj->ni", m, a)
    q1, w1, _ = step_point_mass(mp, mv, ma, params)  # the mirrored step is the mirrored state
    np.testing.assert_allclose(q1, np.einsum("nij,nj->ni", m, p1), atol=1e-12)
    np.testing.assert_allclose(w1, np.einsum("nij,nj->ni", m, v1), atol=1e-12)
    obs, act = transform_hop(m[:1], np.arange(6.0)[None], np.array([[1.0, 2.0, 3.0]]))
    np.testing.assert_allclose(obs[0], np.r_[m[0] @ [0, 1, 2], m[0] @ [3, 4, 5]])
    np.testing.assert_allclose(act[0], m[0] @ [1, 2, 3])


def test_hop_symmetry_stores_mirrored_copies_of_each_flown_decision():
    stored = []
    scenario = eval_scenarios(FREE)[1]
    hops = HopObservation(scenario_env(scenario, FREE), astar_planner)
    env = HopSymmetry(ActionRepeat(hops, 2), stored.append, copies=3, seed=0)
    obs, _ = env.reset()
    flown, done = [], False
    while not done:
        action = _toward(obs)
        next_obs, reward, terminated, truncated, info = env.step(action)
        flown.append((obs, action, next_obs, reward, terminated))
        obs, done = next_obs, terminated or truncated
    assert info["success"] and not info["collision"]
    assert len(stored) == 3 and all(len(b["obs"]) == len(flown) for b in stored)
    o, a, o1, r, t = (np.asarray(c, np.float32) for c in zip(*flown, strict=True))
    for batch in stored:
        np.testing.assert_array_equal(batch["reward"], r)
        np.testing.assert_array_equal(batch["terminated"], t)
        # every copy is one of the 48 symmetries applied to the hop vector, velocity and action
        for i in (0, len(flown) // 2, len(flown) - 1):
            m = [x for x in AXIS_SYMMETRIES if np.allclose(x @ a[i], batch["action"][i])]
            assert any(
                np.allclose(transform_hop(x[None], o[i : i + 1], a[i : i + 1])[0], batch["obs"][i])
                and np.allclose(
                    transform_hop(x[None], o1[i : i + 1], a[i : i + 1])[0], batch["next_obs"][i]
                )
                for x in m
            )


def test_action_repeat_and_held_action_fly_the_same_steps_and_count_them_all():
    log = TrainLog()
    setup = TrainSetup(shape=SHAPE, density="simple", n_scenarios=3, seed=0, max_steps=23)
    env = ActionRepeat(HopObservation(train_env(setup, log), astar_planner), CONTROL_PERIOD)
    obs, info = env.reset(seed=0)
    decisions, done = 0, False
    while not done:
        obs, _, terminated, truncated, info = env.step(_toward(obs))
        decisions, done = decisions + 1, terminated or truncated
    assert log.env_steps == 23 and decisions == 5  # 4 × 5 steps, then the 3 the limit leaves
    calls = []
    act = HeldAction(lambda o: calls.append(o) or np.full(3, len(calls)), period=3)
    out = [act(np.zeros(6))[0] for _ in range(7)]
    assert out == [1, 1, 1, 2, 2, 2, 3] and len(calls) == 3
    with pytest.raises(InvalidInputError, match="period"):
        HeldAction(lambda o: o, period=0)


@pytest.fixture(scope="module")
def trained():
    """RRT-RL trained on 6×6×4 ``simple`` A* hops (3,000 env steps, seed 0)."""
    torch.set_num_threads(1)
    setup = TrainSetup(
        shape=SHAPE,
        density="simple",
        n_scenarios=30,
        seed=0,
        env_steps=3000,
        hidden_sizes=(64, 64),
        batch_size=64,
        max_steps=100,
    )
    result = train_rrt_rl(setup, rrt_iterations=150)
    assert result.log.env_steps <= 3000 and result.log.env_steps > 3000 - CONTROL_PERIOD
    return result


def _hops_reached(make_act) -> float:
    """Fraction of the waypoints after the start reached on the free-space A* hop chains."""
    reached = []
    for scenario in eval_scenarios(FREE):
        env = HopObservation(scenario_env(scenario, FREE), astar_planner)
        obs, info = env.reset()
        act, done = make_act(), False
        while not done:
            obs, _, terminated, truncated, info = env.step(act(obs))
            done = terminated or truncated
        reached.append((env.k - 1 + info["success"]) / (len(env.waypoints) - 1))
    return float(np.mean(reached))


def test_hop_learner_beats_a_random_hop_controller_on_free_space_hops(trained):
    rng = np.random.default_rng(0)
    random_hops = _hops_reached(lambda: lambda o: rng.uniform(-1.0, 1.0, 3))
    learnt = _hops_reached(lambda: HeldAction(trained.predict_one, trained.method.period))
    assert random_hops < 0.15  # measured 0.0 (seed 0)
    assert learnt >= random_hops + 0.4, (learnt, random_hops)


def test_rrt_rl_beats_a_random_policy_on_held_out_simple_scenarios(trained):
    rng = np.random.default_rng(0)

    def make_env(scenario, cfg):
        return HopObservation(scenario_env(scenario, cfg), astar_planner)

    flying = PolicyMethod("random", lambda o: rng.uniform(-1, 1, 3), make_env=make_env)
    random_success = evaluate(flying, E2E)[1]["success_rate"]
    success = evaluate(trained.method, E2E)[1]["success_rate"]
    assert success >= random_success + MARGIN, (success, random_success)
