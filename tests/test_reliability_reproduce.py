"""`irltp reproduce --quick --methods astar,dp` writes bit-identical JSON for the same seed, in
this process and in a fresh one; the Python entry point is repeatable within one process.

Only the ``seconds`` entry of ``config.json`` (wall time) is removed before comparing.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from irltp_lite.cli import main
from irltp_lite.experiments.baselines.base import TrainSetup
from irltp_lite.experiments.reproduce import ReproduceConfig, reproduce

JSON_FILES = ("table1.json", "fig5.json", "reward_ratios.json", "config.json")
ARGS = ["reproduce", "--quick", "--methods", "astar,dp", "--no-progress", "--seed", "4"]


def outputs(folder) -> dict:
    """The JSON files of a reproduction, wall time removed."""
    out = {name: json.loads((folder / name).read_text()) for name in JSON_FILES}
    out["config.json"].pop("seconds")
    return out


@pytest.mark.slow
def test_quick_cli_same_json_here_and_in_a_fresh_process(tmp_path):
    fresh_dir, here_dir = tmp_path / "fresh", tmp_path / "here"
    child = subprocess.Popen(  # runs beside the in-process one
        [sys.executable, "-m", "irltp_lite", *ARGS, "--out", str(fresh_dir)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, OMP_NUM_THREADS="1"),
    )
    try:
        assert main([*ARGS, "--out", str(here_dir)]) == 0
        _, err = child.communicate(timeout=240)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 0, err[-2000:]
    here, fresh = outputs(here_dir), outputs(fresh_dir)
    assert json.dumps(here, sort_keys=True) == json.dumps(fresh, sort_keys=True)
    assert {r["method"] for r in here["table1.json"]} == {"astar", "dp"}
    assert (here_dir / "table1.md").read_bytes() == (fresh_dir / "table1.md").read_bytes()
    assert (here_dir / "table1.csv").read_bytes() == (fresh_dir / "table1.csv").read_bytes()


def test_python_entry_point_repeats_in_one_process(tmp_path):
    setup = TrainSetup(
        shape=(5, 5, 3),
        n_scenarios=4,
        seed=2,
        env_steps=10,
        hidden_sizes=(8,),
        batch_size=8,
        max_steps=60,
    )
    cfg = ReproduceConfig(
        setup=setup, eval_episodes=3, seed=2, methods=("greedy", "astar"), first_episodes=2
    )
    first, second = tmp_path / "a", tmp_path / "b"
    for out in (first, second):
        reproduce(cfg, out, progress=False, log=lambda _msg: None)
    a, b = outputs(first), outputs(second)
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
    other = tmp_path / "c"  # and the numbers do depend on the seed
    reproduce(
        ReproduceConfig(
            setup=TrainSetup(**{**setup.__dict__, "seed": 3}),
            eval_episodes=3,
            seed=3,
            methods=("greedy", "astar"),
            first_episodes=2,
        ),
        other,
        progress=False,
        log=lambda _msg: None,
    )
    assert outputs(other)["table1.json"] != a["table1.json"]


def test_the_full_run_gives_some_learners_their_own_budget_and_env_steps_overrides_it(
    monkeypatch, tmp_path
):
    """``--full``'s budgets (`reproduce.FULL_BUDGETS`) reach the sweep cells through the JSON
    config; ``--env-steps`` replaces them all."""
    import dataclasses

    from irltp_lite.experiments import reproduce as module
    from irltp_lite.experiments.reproduce import FULL_BUDGETS, config_from_json

    full = ReproduceConfig.full(seed=1)
    assert dict(FULL_BUDGETS) == {
        "gail": 150_000,
        "ppo": 500_000,
        "sac": 300_000,
        "gail_ppo": 500_000,
        "airl_ppo": 500_000,
    }
    assert [full.setup_for(m).env_steps for m in ("dqn", "sac", "airl", "ppo")] == [
        60_000,
        300_000,
        60_000,
        500_000,
    ]
    assert config_from_json(json.dumps(dataclasses.asdict(full))) == full
    seen = []
    monkeypatch.setattr(module, "reproduce", lambda cfg, *a, **k: seen.append(cfg) or {})
    args = ["reproduce", "--full", "--methods", "dqn,sac", "--no-progress", "--workers", "1"]
    for extra in ([], ["--env-steps", "1200"]):
        main([*args, *extra, "--out", str(tmp_path / f"out{len(extra)}")])
    assert [seen[0].setup_for(m).env_steps for m in ("dqn", "sac")] == [60_000, 300_000]
    assert [seen[1].setup_for(m).env_steps for m in ("dqn", "sac")] == [1200, 1200]


def test_env_steps_sets_every_learners_budget(tmp_path):
    """``--env-steps`` is one point of a learning curve: the learners stop at it, and the run's
    config.json says so; out of range it is refused before any file is written."""
    out = tmp_path / "point"
    args = ["reproduce", "--quick", "--methods", "dqn", "--no-progress", "--workers", "1"]
    assert main([*args, "--env-steps", "1200", "--out", str(out)]) == 0
    config = json.loads((out / "config.json").read_text())
    assert config["config"]["setup"]["env_steps"] == 1200
    table = json.loads((out / "table2.json").read_text())
    assert table[0]["ours_env_steps"] == 1200  # SB3 counts its steps exactly
    for bad in ("0", "10000001", "1e3"):
        with pytest.raises(SystemExit):
            main([*args, "--env-steps", bad, "--out", str(tmp_path / f"bad{bad}")])
        assert not (tmp_path / f"bad{bad}").exists()
