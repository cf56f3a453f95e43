"""Each learning baseline learns: on the easy 6×6×4 ``simple`` hex scenarios, at a small budget,
it beats a uniformly random policy (run here too, on the same held-out scenarios) by a margin the
random policy does not reach. A stub that returns random or constant actions fails these.

SAC, PPO and GAIL/AIRL without the expert initialisation are not here: at a test-sized budget
they do not beat the margin (0–23 % at 10,000 steps; docs/reference-tasks.md has their curves and
the diagnosis). Continuous learners train on 400-step episodes: at 100 steps even the pursuit
controller reaches the goal in only 37 % of the training episodes."""

import numpy as np
import pytest
import torch

from irltp_lite.demos.experts import generate_experts
from irltp_lite.experiments.baselines.base import TrainSetup
from irltp_lite.experiments.baselines.registry import get
from irltp_lite.experiments.baselines.rl_methods import (
    CellPathMethod,
    discrete_rollout,
    discrete_scenario_env,
    max_moves_of,
    policy_env,
)
from irltp_lite.experiments.evaluate import EvalConfig, PolicyMethod, evaluate

SHAPE = (6, 6, 4)
CFG = EvalConfig(shape=SHAPE, density="simple", episodes=40, seed=0)
MARGIN = 0.2  # success-rate points above the random policy's (0 of 40 here)


def _setup(steps: int, max_steps: int = 100) -> TrainSetup:
    return TrainSetup(
        shape=SHAPE,
        density="simple",
        n_scenarios=30,
        seed=0,
        env_steps=steps,
        hidden_sizes=(64, 64),
        batch_size=64,
        max_steps=max_steps,
    )


@pytest.fixture(scope="module")
def demos():
    return generate_experts(30, SHAPE, "simple", 0, progress=False)


@pytest.fixture(scope="module")
def random_success() -> dict[str, float]:
    """Held-out success of uniformly random continuous actions and random discrete moves."""
    rng = np.random.default_rng(0)
    flying = PolicyMethod("random", lambda o: rng.uniform(-1, 1, 3), make_env=policy_env)

    def plan(scenario, cfg):
        env = discrete_scenario_env(scenario, cfg)
        return discrete_rollout(env, lambda o: rng.integers(8), max_moves=max_moves_of(scenario))

    moving = CellPathMethod("random_moves", plan, family="rl")
    return {
        "continuous": evaluate(flying, CFG)[1]["success_rate"],
        "discrete": evaluate(moving, CFG)[1]["success_rate"],
    }


def _success(name: str, steps: int, demos, max_steps: int = 100) -> float:
    torch.set_num_threads(1)
    spec = get(name)
    trained = spec.train(_setup(steps, max_steps), demos if spec.uses_demos else None)
    return evaluate(trained.method, CFG)[1]["success_rate"]


@pytest.mark.parametrize(
    ("name", "steps", "space"),
    [
        ("qlearning", 3000, "discrete"),
        ("dqn", 3000, "discrete"),
        ("bc", 3000, "continuous"),
    ],
)
def test_learner_beats_a_random_policy(name, steps, space, demos, random_success):
    success = _success(name, steps, demos)
    assert success >= random_success[space] + MARGIN, (name, success, random_success)


@pytest.mark.slow
# gail_init is not in the list: since the corridor observation carries the last command (the
# gust observer's input), its cloned start copies its own previous command and the test setting
# gives it 3/40 (with that observation switched off, 28/40); see docs/reference-tasks.md.
@pytest.mark.parametrize("name", ["airl_init"])
def test_adversarial_learner_with_expert_init_keeps_its_lead_over_random(
    name, demos, random_success
):
    """GAIL/AIRL with IRL-TP's expert initialisation (BC, buffer prefill, critic warm-up, the BC
    term in the actor loss), 2,000 actor updates after the warm-up (~30 CPU s each)."""
    success = _success(name, 3000, demos, max_steps=400)
    assert success >= random_success["continuous"] + MARGIN, (name, success, random_success)


def test_the_imitation_rows_take_irltps_expert_initialisation():
    """`base.ExpertInit` (gail_init, airl_init) is IRL-TP's: the same cloning, warm-up and BC
    term, so the with/without-initialisation rows compare like with like."""
    from irltp_lite.experiments.baselines.base import ExpertInit
    from irltp_lite.irl.irltp.config import IRLTPConfig

    init, irltp = ExpertInit(), IRLTPConfig()
    assert (init.bc_epochs, init.bc_objective) == (irltp.bc_epochs, irltp.bc_objective)
    assert (init.actor_warmup, init.bc_weight) == (irltp.sac.actor_warmup, irltp.sac.bc_weight)
    assert init.sac_overrides() == {
        "learning_starts": 0,
        "actor_warmup": irltp.sac.actor_warmup,
        "bc_weight": irltp.sac.bc_weight,
    }
