"""Benchmark of IRL-TP (paper §3.4, Algorithm 1) on held-out dense 3D scenarios.

Trains IRL-TP on ``n_scenarios`` expert demonstrations (`experts.generate_experts`, the same
scenario seeds as the `TrainSetup`) and scores it with the one harness (`evaluate.evaluate`) on
held-out ``dense`` scenarios; prints one JSON object on stdout (progress on stderr):

* ``harness``: the summary metrics (success rate with its 95 % Wilson interval,
  collisions/100, length, min distance, smoothness, ...);
* ``convergence_episodes``: `metrics.convergence_episode` of the training log;
* ``inference_ms``: `evaluate.inference_ms(agent.predict, obs)`, plus the corridor wrapper's
  per-step cost (``wrapper_ms``) and the bare env step (``env_step_ms``) measured alike;
* ``targets``: the issue's targets (success >= 97.6 %, collisions <= 2/100, convergence <= 340
  episodes, inference <= 0.1 ms/step) and whether each is met;
* ``history``: the per-outer-iteration log of Algorithm 1.

Usage: ``irltp bench irltp [--quick] [--seed N] [--steps N] [--scenarios N] [--patience P]
[--target-entropy H]`` (quick: 6x6x4 worlds, ~1 min; full: the setup of ``irltp reproduce
--full``, 10x10x5 dense, 500 demonstrations, up to 60k env steps, ~5 min on a quiet 2-core
machine, more when shared). Convergence is `metrics.convergence_episode` of every logged training
episode (absolute threshold; None when not converged).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import platform
import sys
import time

import numpy as np
import torch

from irltp_lite.ablations import quick_setup
from irltp_lite.baselines.base import TrainSetup
from irltp_lite.baselines.irltp_method import IRLTPConfig, corridor_policy_env, train_irltp
from irltp_lite.evaluate import EvalConfig, eval_scenarios, evaluate, inference_ms
from irltp_lite.experts import generate_experts
from irltp_lite.metrics import convergence_episode

TARGETS = {
    "success_rate": 0.976,
    "collisions_per_100": 2.0,
    "convergence_episodes": 340,
    "inference_ms": 0.1,
}


def log(msg: str) -> None:
    print(f"[bench_irltp {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def budgets(quick: bool, seed: int) -> tuple[TrainSetup, EvalConfig, IRLTPConfig]:
    """The ablations' budgets (`ablations.quick_setup`); the quick benchmark is shorter still."""
    setup, eval_cfg, cfg = quick_setup(seed, quick=quick)
    if quick:
        setup = dataclasses.replace(setup, env_steps=6000)
        cfg = dataclasses.replace(cfg, steps_per_iteration=500)
    return setup, eval_cfg, cfg


def step_costs(scenario, eval_cfg: EvalConfig, steps: int = 2000) -> dict[str, float]:
    """Median per-step ms of the bare env and of the corridor features on random actions."""
    env = corridor_policy_env(scenario, eval_cfg)
    inner = env.env
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (steps, 3)).astype(np.float32)
    bare, wrap = np.empty(steps), np.empty(steps)
    env.reset(seed=0)
    for i, a in enumerate(actions):
        t0 = time.perf_counter()
        _, _, term, trunc, info = inner.step(a)
        t1 = time.perf_counter()
        env.corridor_features(info["position"])
        bare[i], wrap[i] = t1 - t0, time.perf_counter() - t1
        if term or trunc:
            env.reset(seed=0)
    return {
        "env_step_ms": float(np.median(bare) * 1e3),
        "wrapper_ms": float(np.median(wrap) * 1e3),
        "wrapper_steps_per_s": float(1.0 / np.median(wrap)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, default=None, help="override the env-step budget")
    parser.add_argument("--scenarios", type=int, default=None, help="override the demonstrations")
    parser.add_argument(
        "--patience", type=int, default=None, help="override IRLTPConfig.patience (early stopping)"
    )
    parser.add_argument(
        "--target-entropy", type=float, default=None, help="override IRLTPConfig.target_entropy"
    )
    args = parser.parse_args()
    torch.set_num_threads(1)
    setup, eval_cfg, cfg = budgets(args.quick, args.seed)
    if args.steps is not None:
        setup = dataclasses.replace(setup, env_steps=args.steps)
        cfg = dataclasses.replace(
            cfg, outer_iterations=max(1, args.steps // cfg.steps_per_iteration)
        )
    if args.scenarios is not None:
        setup = dataclasses.replace(setup, n_scenarios=args.scenarios)
    if args.patience is not None:
        cfg = dataclasses.replace(cfg, patience=args.patience)
    if args.target_entropy is not None:
        cfg = dataclasses.replace(cfg, target_entropy=args.target_entropy)
    t0 = time.perf_counter()
    log(f"experts: {setup.n_scenarios} scenarios {setup.shape} {setup.density}")
    demos = generate_experts(
        setup.n_scenarios, setup.shape, setup.density, setup.seed, progress=False
    )
    expert_s = time.perf_counter() - t0
    log(f"training IRL-TP: {setup.env_steps} env steps, K = {cfg.steps_per_iteration}")
    trained = train_irltp(setup, demos, cfg, progress=True)
    trainer = trained.method.trainer
    log(f"evaluating on {eval_cfg.episodes} held-out scenarios")
    scenarios = eval_scenarios(eval_cfg)
    t1 = time.perf_counter()
    _, summary = evaluate(trained.method, eval_cfg, scenarios=scenarios)
    eval_s = time.perf_counter() - t1
    obs, _ = corridor_policy_env(scenarios[0], eval_cfg).reset(seed=0)
    infer = inference_ms(trained.predict_one, obs)
    costs = step_costs(scenarios[0], eval_cfg)
    conv = convergence_episode(trained.log.success)  # None: not converged
    measured = {
        "success_rate": summary["success_rate"],
        "collisions_per_100": summary["collisions_per_100"],
        "convergence_episodes": math.inf if conv is None else conv,
        "inference_ms": infer,
    }
    met = {
        k: (measured[k] >= v if k == "success_rate" else measured[k] <= v)
        for k, v in TARGETS.items()
    }
    converged_any = conv is not None
    out = {
        "benchmark": "irltp",
        "quick": args.quick,
        "seed": args.seed,
        "setup": dataclasses.asdict(setup),
        "config": dataclasses.asdict(trainer.config),
        "eval": {
            "shape": eval_cfg.shape,
            "density": eval_cfg.density,
            "episodes": eval_cfg.episodes,
            "goal_radius": eval_cfg.goal_radius,
        },
        "harness": summary,
        "convergence_episodes": conv,
        "convergence_defined": converged_any,
        "train_episodes": trained.log.episodes,
        "kept_episodes": len(trained.log.kept_success),
        "train_success_rate": float(np.mean(trained.log.success)) if trained.log.episodes else 0.0,
        "outer_iterations": trainer.iteration,
        "converged_at_epsilon": trainer.converged,
        "stopped_early": trainer.stalled,
        "selected_iteration": trainer.selected_iteration,
        "inference_ms": infer,
        **costs,
        "targets": TARGETS,
        "targets_met": met,
        "seconds": {
            "experts": expert_s,
            "train": trained.log.seconds,
            "eval": eval_s,
            "total": time.perf_counter() - t0,
        },
        "history": trainer.history,
        "machine": {
            "python": platform.python_version(),
            "torch": torch.__version__,
            "note": "2 shared cores; timings are noisy",
        },
    }
    print(json.dumps(out, default=float))


if __name__ == "__main__":
    main()
