"""The learning-curve ranking of `benchmarks/bench_baselines.py` pools seeds before its interval."""

import importlib.util
from pathlib import Path

import pytest

from irltp_lite.experiments.metrics import wilson_interval

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture
def bench(monkeypatch):
    monkeypatch.syspath_prepend(str(BENCH))  # it imports its sibling bench_sac
    spec = importlib.util.spec_from_file_location("bench_baselines", BENCH / "bench_baselines.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_pooled_ranking_pools_seeds_and_files_before_the_wilson_interval(bench):
    a = {
        "held_out_episodes": 30,
        "methods": {
            "sac": [{"seed": 0, "budget": 10, "success_rate": 0.1}],
            "ppo": [{"seed": 0, "budget": 10, "success_rate": 0.5}],
        },
    }
    b = {
        "held_out_episodes": 20,
        "methods": {"sac": [{"seed": 1, "budget": 10, "success_rate": 0.5}]},
    }
    ranking = bench.pooled_ranking([a, b])
    assert [r["method"] for r in ranking] == ["ppo", "sac"]
    sac = ranking[1]
    assert (sac["successes"], sac["episodes"], sac["seeds"]) == (13, 50, 2)  # 3/30 + 10/20
    assert (sac["ci_low"], sac["ci_high"]) == pytest.approx(wilson_interval(13, 50))
    assert sac["success_rate"] == pytest.approx(0.26)
