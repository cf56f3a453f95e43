"""The learned r_θ against r_θ ≡ 0 on a fixed small seed (gusty 6×6×4, residual IRL-TP).

At this scale both policies fly every held-out world (measured, docs/irltp.md), so the task's
success cannot tell them apart; what r_θ changes is how close SAC's policy comes to the expert:
the held-out demonstrations' log-likelihood (the selection score, no env step) is measurably
higher with the learned reward, and the learned r_θ rewards speed less where the rays see
obstacles close (the expert slows there) than where they see none.

Measured on this seed (2026-12-17), with the expert's flights replayed along their own routes
(the default): held-out log-likelihood −0.08 against −1.54 nats a step for r_θ ≡ 0, from the
same cloned start (−3.10); the change of r_θ when the expert's speed grows by 0.1 of max speed is
−0.0032 in the tightest quarter of `min_planar_ray` and +0.0034 in the widest. (With the policy's
corridor for the replay it was −0.049 and −0.047: the speed term is much weaker now.)
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from irltp_lite.demos.experts import generate_experts
from irltp_lite.experiments.ablations import quick_setup
from irltp_lite.experiments.baselines.irltp_method import train_irltp
from irltp_lite.irl.irltp import reward_values

STEPS, DEMOS, SEED = 2500, 15, 0


def _setup():
    setup, _, cfg = quick_setup(SEED)
    setup = dataclasses.replace(setup, disturbance="gusty", env_steps=STEPS, n_scenarios=DEMOS)
    return setup, cfg.updated(steps_per_iteration=500)


def speed_penalty(trainer, quantile: float = 0.25, dv: float = 0.1) -> tuple[float, float]:
    """Mean change of r_θ on the expert's transitions when their ``speed`` feature grows by
    ``dv`` (of max speed): over the tightest and the widest ``quantile`` of ``min_planar_ray``."""
    f, d = trainer.features, trainer.demos
    raw = f.raw(d.obs, d.actions, d.next_obs)
    speed, ray = f.names.index("speed"), f.names.index("min_planar_ray")

    def reward(x: np.ndarray) -> np.ndarray:
        z = torch.as_tensor(((x - f.mean) / f.scale).astype(np.float32))
        with torch.no_grad():
            cfg = trainer.config
            return reward_values(trainer.reward_net, z, cfg.reward_bound, cfg.terminal)[0].numpy()

    faster = raw.copy()
    faster[:, speed] += dv
    delta = reward(faster) - reward(raw)
    low, high = np.quantile(raw[:, ray], [quantile, 1.0 - quantile])
    return float(delta[raw[:, ray] <= low].mean()), float(delta[raw[:, ray] >= high].mean())


@pytest.mark.slow
def test_learned_reward_beats_zero_reward_on_held_out_likelihood():
    setup, cfg = _setup()
    demos = generate_experts(
        DEMOS, setup.shape, setup.density, SEED, progress=False, disturbance="gusty"
    )
    learned = train_irltp(setup, demos, cfg, progress=False).method.trainer
    zero = train_irltp(setup, demos, cfg.updated(zero_reward=True), progress=False).method.trainer
    # same cloned start (same demonstrations, same seed), then SAC under r_θ or under 0
    assert learned.history[0]["selection_score"] == pytest.approx(
        zero.history[0]["selection_score"], abs=0.5
    )
    assert learned.best_score > zero.best_score + 1.0  # nats per held-out expert step
    tight, wide = speed_penalty(learned)
    assert tight < 0.0 < wide  # faster costs reward near obstacles, not in the open
    assert speed_penalty(zero) == (0.0, 0.0)
