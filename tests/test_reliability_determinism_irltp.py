"""IRL-TP (Algorithm 1) gives bit-identical JSON for the same seed: twice in this process and
once in a fresh interpreter (this file run as a script prints the fingerprint).

The fingerprint holds the per-iteration history (feature gap, losses, α), SHA-256 of the policy
and reward-network weights, and the harness summary on held-out scenarios (``corridor_time``,
and the history's ``seconds``, wall-clock figures, removed).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import subprocess
import sys

import pytest


def _sha(*modules) -> str:
    h = hashlib.sha256()
    for m in modules:
        for name, t in sorted(m.state_dict().items()):
            h.update(name.encode())
            h.update(t.detach().cpu().contiguous().numpy().tobytes())
    return h.hexdigest()


def fingerprint(seed: int = 1) -> dict:
    import torch

    from irltp_lite.demos.experts import generate_experts
    from irltp_lite.experiments.baselines.base import TrainSetup
    from irltp_lite.experiments.baselines.registry import METHODS
    from irltp_lite.experiments.evaluate import EvalConfig, evaluate
    from irltp_lite.irl.irltp import IRLTPConfig

    torch.set_num_threads(1)
    setup = TrainSetup(
        shape=(5, 5, 3),
        n_scenarios=3,
        seed=seed,
        env_steps=200,
        hidden_sizes=(16, 16),
        batch_size=16,
        max_steps=60,
    )
    demos = generate_experts(3, setup.shape, setup.density, setup.seed, progress=False)
    config = IRLTPConfig().updated(
        outer_iterations=2,
        steps_per_iteration=100,
        reward_hidden=(16, 16),
        bc_epochs=2,
        buffer_size=2000,
        learning_starts=50,
    )
    tm = METHODS["irltp"].train(setup, demos, config=config, progress=False)
    trainer = tm.method.trainer
    _, summary = evaluate(tm.method, EvalConfig(shape=setup.shape, episodes=2, seed=seed + 1))
    summary.pop("corridor_time", None)
    out = {
        "history": [{k: v for k, v in h.items() if k != "seconds"} for h in trainer.history],
        "bc_losses": trainer.bc_losses,
        "policy_sha256": _sha(trainer.agent.actor, trainer.agent.critic),
        "reward_sha256": _sha(trainer.reward_net),
        "task_return": tm.log.task_return,
        "summary": summary,
    }
    return json.loads(json.dumps(out))


@pytest.mark.slow
def test_irltp_same_seed_bit_identical_here_and_in_a_fresh_process():
    child = subprocess.Popen(
        [sys.executable, __file__], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        first, second = fingerprint(), fingerprint()
        out, err = child.communicate(timeout=240)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 0, err[-2000:]
    fresh = json.loads(out.strip().splitlines()[-1])
    a = json.dumps(first, sort_keys=True)
    assert a == json.dumps(second, sort_keys=True)
    assert a == json.dumps(fresh, sort_keys=True)
    assert len(first["history"]) == 2  # both outer iterations ran and were recorded


if __name__ == "__main__":
    with contextlib.redirect_stdout(sys.stderr):
        result = fingerprint()
    print(json.dumps(result))
