"""Learn one reward from the published expert cases and score its MaxEnt policy on held-out cases.

The experiment behind ``irltp irl fit`` (the CLI contract of docs/architecture.md): tabular (Ziebart 2008/2010) or deep
(Wulfmeier 2015) MaxEnt IRL, as in IRL-TP §3.2, on the hex MDP of every case (its own obstacles,
start and goal; axial topology, absorbing goal), one reward shared by all training cases.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from irltp_lite.errors import InvalidInputError
from irltp_lite.irl.maxent import (
    IrlProblem,
    MaxEntConfig,
    build_problem,
    compact_features,
    maxent_irl,
    soft_value_iteration,
)
from irltp_lite.mdp import TabularMDP, hex_goal_features, trajectory_from_cells
from irltp_lite.provenance import run_provenance

if TYPE_CHECKING:
    from irltp_lite.training_log import ScalarLogger


METHODS = ("tabular", "deep")


@dataclass(frozen=True)
class FitConfig:
    """Settings of the dataset experiment."""

    method: str = "tabular"
    """``"tabular"`` (linear reward on φ(s, a)) or ``"deep"`` (MLP r_θ(φ(s), a))."""
    seed: int = 0
    """Seed of the train/hold-out split and of the network initialisation."""
    horizon: int | None = None
    """Time steps; default twice the longest training path (in cells)."""
    holdout: float = 0.15
    """Fraction of the training cases held out for early stopping on their likelihood."""
    maxent: MaxEntConfig = field(
        default_factory=lambda: MaxEntConfig(iterations=60, lr=0.2, l2=1e-2, patience=8)
    )
    """Tabular settings (``horizon`` is overridden)."""
    deep: dict = field(
        default_factory=lambda: dict(
            iterations=80, lr=1e-2, weight_decay=1e-4, patience=6, eval_every=2
        )
    )
    """Deep settings: keyword arguments of `DeepMaxEntConfig` (``horizon``, ``seed`` are set)."""


# φ(s) columns of `hex_goal_features` the deep reward sees: bias, BFS and hex distance, level,
# the signs of the goal offset and the optimal-move mask (discrete, so few distinct rows).
DEEP_STATE_COLUMNS = (0, 1, 2, 3, 9, 10, 11, 12, *range(13, 21))


def case_features(case: object, method: str) -> tuple[np.ndarray, np.ndarray]:
    """Compact features of one case: φ(s, a) (tabular) or φ(s) ⊕ one-hot(a) ⊕ move features (deep).

    Tabular: the 78 state-action features of `hex_goal_features` (move one-hot, change of BFS
    and hex distance, and the optimal-pair products that express the expert's tie-break).
    Deep: 16 state features (`DEEP_STATE_COLUMNS`), the move one-hot and the two
    distance-change one-hots (30 inputs); the network has to learn the move × optimal-move
    interactions itself. Rows of moves that are never taken (invalid, or from the goal) are
    zeroed so that they share one feature row.
    """
    from irltp_lite.irl.deep import state_action_inputs

    world, goal = case.world, case.goal  # type: ignore[attr-defined]
    state, _, sa, _ = hex_goal_features(world, goal)
    if method == "tabular":
        x = sa
    else:
        x = state_action_inputs(state[:, DEEP_STATE_COLUMNS], sa.shape[1], sa[:, :, 8:14])
    used = world.neighbor_table >= 0
    used[world.index(goal)] = False
    return compact_features(np.where(used[:, :, None], x, 0.0))


def cases_problem(cases: Sequence[object], method: str) -> IrlProblem:
    """The stacked IRL problem of dataset cases (one MDP and one demonstration each)."""
    mdps, trajs, feats = [], [], []
    for case in cases:
        mdps.append(TabularMDP.from_case(case, features=False))
        trajs.append([trajectory_from_cells(case.world, case.path)])  # type: ignore[attr-defined]
        feats.append(case_features(case, method))
    return build_problem(mdps, trajs, features=feats)


def policy_metrics(problem: IrlProblem, reward: np.ndarray, *, horizon: int) -> dict[str, float]:
    """Score the MaxEnt policy of ``reward`` ``(S, A)`` on the demonstrations of ``problem``.

    Returns ``nll_per_step`` (mean −log π_t(a_t|s_t) over expert moves), ``uniform_nll_per_step``
    (mean log of the number of valid moves), ``action_agreement`` (expert move = argmax π_t),
    ``success_rate`` (greedy rollout of argmax π_t from the start reaches the goal within the
    horizon) and ``length_ratio`` (mean greedy / expert number of moves over successes).
    """
    mdp = problem.mdp
    policy = soft_value_iteration(mdp, reward, horizon=horizon, keep_q=False).policy
    t, s, a, _ = problem.steps
    p = policy[t, s, a]
    starts = np.flatnonzero(problem.start)
    expert_len = np.bincount(np.searchsorted(starts, _episode_of(problem)), minlength=len(starts))
    cur, moves = starts.copy(), np.zeros(len(starts), dtype=np.int64)
    done = mdp.absorbing[cur]
    for step in range(horizon):  # greedy rollouts of all cases at once
        act = policy[step, cur].argmax(axis=1)
        cur = np.where(done, cur, mdp.next_state[cur, act])
        moves += ~done
        done = mdp.absorbing[cur]
    success = mdp.terminal[cur]
    return {
        "nll_per_step": float(-np.log(p).mean()),
        "uniform_nll_per_step": float(np.log(mdp.valid[s].sum(axis=1)).mean()),
        "action_agreement": float((policy[t, s].argmax(axis=1) == a).mean()),
        "success_rate": float(success.mean()),
        "length_ratio": float((moves[success] / expert_len[success]).mean())
        if success.any()
        else float("nan"),
    }


def _episode_of(problem: IrlProblem) -> np.ndarray:
    """State index of the start of the episode each demonstrated move belongs to."""
    t, s, _, _ = problem.steps
    first = np.flatnonzero(t == 0)
    return s[first][np.cumsum(t == 0) - 1]


def fit_reward(
    cases: Sequence[object],
    config: FitConfig,
    *,
    progress: bool = False,
    logger: ScalarLogger | None = None,
) -> tuple[Callable[[np.ndarray], np.ndarray], dict]:
    """Learn one reward from ``cases``; returns ``row_reward(table) -> (U,)`` and a summary.

    ``logger`` (a `training_log.ScalarLogger`) receives each iteration's scalars.
    """
    if config.method not in METHODS:
        raise InvalidInputError(f"unknown method {config.method!r}; use one of {METHODS}")
    if len(cases) < 2:
        raise InvalidInputError("irl fit needs at least two training cases")
    horizon = config.horizon or 2 * max(len(c.path) for c in cases)  # type: ignore[attr-defined]
    order = np.random.default_rng(config.seed).permutation(len(cases))
    n_val = min(max(1, round(config.holdout * len(cases))), len(cases) - 1)
    fit_part = cases_problem([cases[i] for i in order[n_val:]], config.method)
    val_part = cases_problem([cases[i] for i in order[:n_val]], config.method)
    if config.method == "tabular":
        cfg = replace(config.maxent, horizon=horizon)
        res = maxent_irl(
            fit_part, config=cfg, validation=val_part, progress=progress, logger=logger
        )
        theta = res.theta
        summary = dict(iterations=res.iterations, converged=res.converged, history=res.history)
        return (lambda table: np.asarray(table) @ theta), {**summary, "horizon": horizon}
    from irltp_lite.irl.deep import DeepMaxEntConfig, deep_maxent_irl

    dcfg = DeepMaxEntConfig(**{**config.deep, "horizon": horizon, "seed": config.seed})
    res = deep_maxent_irl(
        fit_part, config=dcfg, validation=val_part, progress=progress, logger=logger
    )
    summary = dict(
        iterations=res.iterations,
        converged=res.converged,
        history=res.history,
        best_iteration=res.best_iteration,
    )
    return res.row_rewards, {**summary, "horizon": horizon}


def run_fit(
    train_spec: str,
    eval_spec: str,
    *,
    method: str = "tabular",
    seed: int = 0,
    progress: bool = False,
    config: FitConfig | None = None,
    strict: bool = False,
    logger: ScalarLogger | None = None,
) -> dict:
    """``irltp irl fit``: load the cases, fit on TRAIN, score on EVAL (the keys of docs/architecture.md).

    Invalid case files inside the requested ranges are skipped and listed under
    ``invalid_cases`` (``{set, case, file, reason}``); ``strict`` fails on the first instead."""
    from irltp_lite.datasets import load_cases

    t0 = time.perf_counter()
    config = config or FitConfig(method=method, seed=seed)
    train_set = load_cases(train_spec, layout="axial", strict=strict)
    eval_set = load_cases(eval_spec, layout="axial", strict=strict)
    train, evaluation = train_set.cases, eval_set.cases
    if not train or not evaluation:
        spec, bad = (train_spec, train_set) if not train else (eval_spec, eval_set)
        why = (
            f" (first: {bad.invalid[0]['file']}: {bad.invalid[0]['reason']})" if bad.invalid else ""
        )
        raise InvalidInputError(f"no valid cases in {spec}{why}")
    row_reward, summary = fit_reward(train, config, progress=progress, logger=logger)
    horizon = max(summary["horizon"], 2 * max(len(c.path) for c in evaluation))
    eval_problem = cases_problem(evaluation, config.method)
    metrics = policy_metrics(
        eval_problem, eval_problem.reward(row_reward(eval_problem.table)), horizon=horizon
    )
    hist = summary["history"]
    return {
        "method": config.method,
        "train_cases": len(train),
        "eval_cases": len(evaluation),
        "iterations": int(summary["iterations"]),
        "converged": bool(summary["converged"]),
        "seconds": round(time.perf_counter() - t0, 2),
        "eval": metrics,
        "seed": config.seed,
        "horizon": int(horizon),
        "train_nll_per_step": float(hist["nll_per_step"][-1]),
        "holdout_nll_per_step": float(min(hist["val_nll_per_step"])),
        "layout": "axial",
        "invalid_cases": [
            {"set": name, **bad}
            for name, cases in (("train", train_set), ("eval", eval_set))
            for bad in cases.invalid
        ],
        **run_provenance(),
    }
