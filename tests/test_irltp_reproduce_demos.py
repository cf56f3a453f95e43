"""`irltp reproduce --demos PATH`: the reproduction learns from the given demonstrations."""

from __future__ import annotations

import dataclasses
import json

import pytest

from irltp_lite.cli import main
from irltp_lite.demos.experts import generate_experts
from irltp_lite.demos.storage import save_demonstrations
from irltp_lite.experiments.reproduce import ReproduceConfig, reproduce, run_demonstrations


@pytest.fixture(scope="module")
def demos_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("demos") / "experts.npz"
    save_demonstrations(path, generate_experts(4, (5, 5, 3), "medium", seed=7, progress=False))
    return path


@pytest.mark.slow
def test_reproduce_learns_from_the_given_demonstrations(demos_file, tmp_path):
    quick = ReproduceConfig.quick(seed=2)
    setup = dataclasses.replace(quick.setup, shape=(5, 5, 3), n_scenarios=50, env_steps=200)
    cfg = dataclasses.replace(
        quick, setup=setup, methods=("bc",), eval_episodes=2, demos=str(demos_file)
    )
    demos = run_demonstrations(cfg.setup, cfg.demos)
    assert len(demos) == 4  # the file's, not the setup's 50 generated flights
    assert [d.seed for d in demos] == [
        d.seed for d in generate_experts(4, (5, 5, 3), "medium", seed=7, progress=False)
    ]
    results = reproduce(cfg, tmp_path / "out", progress=False, log=lambda _msg: None)
    assert set(results) == {"bc"}
    config = json.loads((tmp_path / "out" / "config.json").read_text())
    assert config["config"]["demos"] == str(demos_file)


def test_reproduce_rejects_a_bad_demos_file(tmp_path, capsys):
    bad = tmp_path / "nothing.npz"
    bad.write_bytes(b"not an npz")
    out = tmp_path / "out"
    code = main(["reproduce", "--quick", "--methods", "bc", "--demos", str(bad), "--out", str(out)])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nothing.npz" in err[0]
    assert not out.exists()
