"""Same seed, same numbers: bit-identical JSON from `irl fit` (tabular, deep), SAC and baselines
(Q-learning, MaxEnt IRL, SAC via the registry), twice in this process and once in a fresh one.

Wall-clock fields (``seconds``, ``corridor_time``, ``inference_ms``) are the only ones removed
before comparing: they measure the machine, not the algorithm. Run as a script
(``python tests/test_reliability_determinism.py DATASET KEY…``) it prints the fingerprints as
JSON: that is the fresh process.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import subprocess
import sys

import pytest

TIMING_KEYS = {"seconds", "corridor_time", "inference_ms", "train_seconds"}
KEYS = ("irl_tabular", "irl_deep", "sac", "qlearning", "maxent")


def strip_timing(obj):
    """``obj`` without wall-clock entries; floats kept exactly (JSON repr round-trips)."""
    if isinstance(obj, dict):
        return {k: strip_timing(v) for k, v in obj.items() if k not in TIMING_KEYS}
    if isinstance(obj, list | tuple):
        return [strip_timing(v) for v in obj]
    return obj


def _cli_json(argv: list[str]) -> dict:
    from irltp_lite.cli import main

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(argv) == 0
    return json.loads(buf.getvalue())


def _irl(dataset: str, method: str) -> dict:
    return _cli_json(
        [
            "irl",
            "fit",
            "--data",
            f"{dataset}:0-4",
            "--eval",
            f"{dataset}:5-6",
            "--method",
            method,
            "--seed",
            "3",
            "--json",
        ]
    )


def _sac() -> dict:
    import numpy as np
    import torch

    from irltp_lite.cli.commands.train import make_env, weights_sha256
    from irltp_lite.rl import SAC, SACConfig

    torch.set_num_threads(1)
    env = make_env("irltp_lite/HexNav3D-v0", (4, 4, 3), "dense", 80)
    cfg = SACConfig(
        hidden_sizes=(16, 16), batch_size=16, learning_starts=40, buffer_size=1000, seed=5
    )
    agent = SAC(env, cfg).learn(200, progress=False)
    obs = np.linspace(-1, 1, 2 * agent.obs_dim, dtype=np.float32).reshape(2, -1)
    return {
        "returns": agent.episode_returns,
        "weights": weights_sha256(agent),
        "log_alpha": agent.log_alpha,
        "actions": agent.predict(obs).tolist(),
    }


def _baseline(name: str) -> dict:
    import torch

    from irltp_lite.demos.experts import generate_experts
    from irltp_lite.experiments.baselines.base import TrainSetup
    from irltp_lite.experiments.baselines.registry import METHODS
    from irltp_lite.experiments.evaluate import EvalConfig, evaluate

    torch.set_num_threads(1)
    setup = TrainSetup(
        shape=(5, 5, 3),
        n_scenarios=4,
        seed=1,
        env_steps=300,
        hidden_sizes=(16, 16),
        batch_size=16,
        max_steps=60,
    )
    demos = generate_experts(4, setup.shape, setup.density, setup.seed, progress=False)
    tm = METHODS[name].train(setup, demos, progress=False)
    episodes, summary = evaluate(tm.method, EvalConfig(shape=setup.shape, episodes=3, seed=2))
    flights = hashlib.sha256()  # every evaluated position and action, bit for bit
    for e in episodes:
        flights.update(e.positions.tobytes())
        flights.update(e.actions.tobytes())
    return {
        "summary": summary,
        "task_return": tm.log.task_return,
        "success": tm.log.success,
        "env_steps": tm.log.env_steps,
        "flights_sha256": flights.hexdigest(),
    }


def fingerprint(key: str, dataset: str) -> dict:
    """The JSON result of one trainer, timing removed."""
    if key.startswith("irl_"):
        out = _irl(dataset, key.removeprefix("irl_"))
    elif key == "sac":
        out = _sac()
    else:
        out = _baseline(key)
    return json.loads(json.dumps(strip_timing(out)))  # what a JSON file would hold


class FreshProcess:
    """Every fingerprint computed once in a fresh interpreter, running beside the tests."""

    def __init__(self, dataset: str) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, __file__, dataset, *KEYS],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        self._result: dict | None = None

    def result(self) -> dict:
        if self._result is None:
            out, err = self.proc.communicate(timeout=300)
            assert self.proc.returncode == 0, err[-2000:]
            self._result = json.loads(out.strip().splitlines()[-1])
        return self._result


@pytest.fixture(scope="module")
def fresh(dataset_path):
    runner = FreshProcess(str(dataset_path))
    yield runner
    if runner.proc.poll() is None:
        runner.proc.kill()
        runner.proc.wait()


@pytest.mark.slow
@pytest.mark.parametrize("key", KEYS)
def test_same_seed_bit_identical_json_in_process_and_fresh(key, dataset_path, fresh):
    first = fingerprint(key, str(dataset_path))
    second = fingerprint(key, str(dataset_path))
    assert json.dumps(first, sort_keys=True) == json.dumps(second, sort_keys=True)
    assert json.dumps(first, sort_keys=True) == json.dumps(fresh.result()[key], sort_keys=True)


def test_another_seed_changes_the_numbers():
    """The fingerprint is sensitive: a different seed gives a different SAC run."""
    import torch

    from irltp_lite.cli.commands.train import make_env, weights_sha256
    from irltp_lite.rl import SAC, SACConfig

    torch.set_num_threads(1)
    env = make_env("irltp_lite/HexNav3D-v0", (4, 4, 3), "dense", 80)
    hashes = {
        weights_sha256(
            SAC(
                env,
                SACConfig(
                    hidden_sizes=(8,), batch_size=8, learning_starts=20, buffer_size=200, seed=s
                ),
            ).learn(40, progress=False)
        )
        for s in (0, 1)
    }
    assert len(hashes) == 2


def test_strip_timing_removes_only_wall_clock_keys():
    raw = {"seconds": 1.5, "eval": {"corridor_time": 0.1, "flight_time": 3.0}, "x": [1, 2]}
    assert strip_timing(raw) == {"eval": {"flight_time": 3.0}, "x": [1, 2]}


if __name__ == "__main__":
    dataset_arg, *keys = sys.argv[1:]
    with contextlib.redirect_stdout(sys.stderr):  # progress chatter off the JSON line
        result = {k: fingerprint(k, dataset_arg) for k in keys}
    print(json.dumps(result))
