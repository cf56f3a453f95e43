"""One command for the paper's Tables 1–2, Figs. 4–5 and the abstract's reward ratios.

`reproduce(config, out)` generates the expert demonstrations, trains every learning method on the
same training scenarios with the same budget, scores every method with the one harness
(`irltp_lite.evaluate`) on the same held-out scenarios, and writes:

* ``table1.{md,csv,json}``: length, energy, flight time, instability, success (Table 1);
* ``table2.{md,csv,json}``: success, length, min distance, smoothness, collisions/100,
  convergence episodes, inference ms/step (Table 2);
* ``fig4.png``: training curves of the task reward (Fig. 4) and ``reward_ratios.json``;
* ``fig5.png`` and ``fig5.json``: corridor time and safe area at simple/medium/dense (Fig. 5);
* ``config.json``: the configuration, seeds and package versions.

The paper's values stand beside ours in every table, labelled as the paper's; they come from a
simulator that is not public, so only rankings and ratios are comparable.
"""

from __future__ import annotations

import csv
import io
import platform
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from irltp_lite import paper
from irltp_lite.baselines.base import TrainedMethod, TrainSetup
from irltp_lite.errors import InvalidInputError
from irltp_lite.evaluate import EvalConfig, eval_scenarios, evaluate, inference_ms
from irltp_lite.fileio import atomic_write, atomic_write_json, atomic_write_text
from irltp_lite.metrics import convergence_episode

TABLE1_METHODS = (
    "greedy",
    "astar",
    "rrt_star",
    "mip",
    "dp",
    "qlearning",
    "dqn",
    "ppo",
    "sac",
    "bc",
    "gail",
    "airl",
    "rrt_rl",
    "maxent",
    "irltp",
)
TABLE2_METHODS = ("dqn", "ppo", "sac", "bc", "gail", "irltp")
FIG5_METHODS = ("dqn", "ppo", "sac", "gail", "irltp")
FIG5_DENSITIES = ("simple", "medium", "dense")
RL_BASELINES = ("dqn", "ppo", "sac")  # the "RL baselines" of the abstract's reward ratios


@dataclass(frozen=True)
class ReproduceConfig:
    """A reproduction run: training setup, evaluation, which methods.

    Attributes:
        setup: training scenarios and budgets of the learning methods.
        eval_episodes: held-out scenarios per method (and per density for Fig. 5).
        seed: master seed (training scenarios, learners, held-out set, bootstrap).
        methods: which methods to run (default: every method of Tables 1–2).
        first_episodes: the abstract's "first 200 training episodes" window.
    """

    setup: TrainSetup = field(default_factory=TrainSetup)
    eval_episodes: int = 100
    seed: int = 0
    methods: tuple[str, ...] = TABLE1_METHODS
    first_episodes: int = 200

    @classmethod
    def quick(cls, seed: int = 0) -> ReproduceConfig:
        """≤ 10 min on 2 cores: small worlds and budgets (rankings only indicative)."""
        setup = TrainSetup(
            shape=(8, 8, 4),
            n_scenarios=100,
            seed=seed,
            env_steps=4000,
            hidden_sizes=(64, 64),
            batch_size=64,
            max_steps=300,
        )
        return cls(setup=setup, eval_episodes=20, seed=seed, first_episodes=20)

    @classmethod
    def full(cls, seed: int = 0) -> ReproduceConfig:
        """The full run (≤ 3 h on 2 cores): 500 demonstrations, 10×10×5 dense worlds."""
        setup = TrainSetup(
            shape=(10, 10, 5),
            n_scenarios=500,
            seed=seed,
            env_steps=60_000,
            hidden_sizes=(128, 128),
            batch_size=128,
            max_steps=400,
        )
        return cls(setup=setup, eval_episodes=100, seed=seed)

    def eval_config(self, density: str | float | None = None) -> EvalConfig:
        return EvalConfig(
            shape=self.setup.shape,
            density=self.setup.density if density is None else density,
            episodes=self.eval_episodes,
            seed=self.seed,
        )


@dataclass
class MethodResult:
    """Everything measured of one method."""

    name: str
    family: str
    summary: dict[str, float]
    convergence_episodes: float
    inference_ms: float
    train_seconds: float
    task_returns: list[float]
    fig5: dict[str, dict[str, float]] = field(default_factory=dict)


def _train_all(cfg: ReproduceConfig, demos, *, progress: bool) -> dict[str, TrainedMethod]:
    from irltp_lite.baselines.registry import METHODS

    unknown = [m for m in cfg.methods if m not in METHODS]
    if unknown:
        raise InvalidInputError(f"unknown method(s) {unknown}; known: {sorted(METHODS)}")
    trained = {}
    for name in cfg.methods:
        t0 = time.perf_counter()
        trained[name] = METHODS[name].train(cfg.setup, demos, progress=progress)
        trained[name].log.seconds = trained[name].log.seconds or time.perf_counter() - t0
    return trained


def _score(
    name: str, tm: TrainedMethod, cfg: ReproduceConfig, scenarios, probe_obs
) -> MethodResult:
    _, summary = evaluate(tm.method, cfg.eval_config(), scenarios=scenarios)
    log = tm.log
    conv = float(convergence_episode(log.success)) if log.episodes else float("nan")
    infer = inference_ms(tm.predict_one, probe_obs) if tm.predict_one is not None else float("nan")
    return MethodResult(
        name, tm.method.family, summary, conv, infer, log.seconds, list(log.task_return)
    )


def _fig5(result: MethodResult, tm: TrainedMethod, cfg: ReproduceConfig) -> None:
    for density in FIG5_DENSITIES:
        _, s = evaluate(tm.method, cfg.eval_config(density))
        result.fig5[density] = {
            "corridor_time": s["corridor_time"],
            "safe_area": s["safe_area"],
            "success_rate": s["success_rate"],
        }


def reward_ratios(results: dict[str, MethodResult], first: int) -> dict[str, float]:
    """IRL-TP's mean task return over the first ``first`` training episodes and over the last
    10 % of training, divided by the mean of the RL baselines' (the abstract's 1.6× and 1.3×).

    Returns are shifted by the lowest return of any method so that the ratio of two negative
    means is still "higher is better"; the shift is reported.
    """
    have = [m for m in RL_BASELINES if m in results and results[m].task_returns]
    if "irltp" not in results or not results["irltp"].task_returns or not have:
        return {}
    everything = np.concatenate([results[m].task_returns for m in (*have, "irltp")])
    shift = float(-min(0.0, everything.min()))

    def window(returns: list[float], part: str) -> float:
        r = np.asarray(returns, dtype=np.float64) + shift
        return float(r[:first].mean() if part == "first" else r[-max(1, len(r) // 10) :].mean())

    out = {"shift": shift}
    for part, key in (("first", "first_episodes"), ("last", "end_of_training")):
        base = np.mean([window(results[m].task_returns, part) for m in have])
        out[key] = window(results["irltp"].task_returns, part) / base if base > 0 else float("nan")
    return out


def _rows(results: dict[str, MethodResult], table: int) -> list[dict]:
    rows = []
    names = TABLE1_METHODS if table == 1 else TABLE2_METHODS
    for name in names:
        if name not in results:
            continue
        r, s = results[name], results[name].summary
        if table == 1:
            ours = {
                "trajectory_length": s["trajectory_length"],
                "energy": s["energy"],
                "flight_time": s["flight_time"],
                "instability": s["instability"],
                "success_rate": 100 * s["success_rate"],
                "success_ci95": f"{100 * s['success_ci_low']:.1f}–{100 * s['success_ci_high']:.1f}",
            }
            theirs = dict(
                zip(paper.PAPER_TABLE1_COLUMNS, paper.PAPER_TABLE1.get(name, ()), strict=False)
            )
        else:
            ours = {
                "success_rate": 100 * s["success_rate"],
                "trajectory_length": s["trajectory_length"],
                "min_distance": s["min_distance"],
                "smoothness": s["smoothness"],
                "collisions_per_100": s["collisions_per_100"],
                "convergence_episodes": r.convergence_episodes,
                "inference_ms": r.inference_ms,
            }
            theirs = dict(
                zip(paper.PAPER_TABLE2_COLUMNS, paper.PAPER_TABLE2.get(name, ()), strict=False)
            )
        row = {"method": name, **{f"ours_{k}": v for k, v in ours.items()}}
        row.update({f"paper_{k}": v for k, v in theirs.items()})
        rows.append(row)
    return rows


def _fmt(v) -> str:
    if isinstance(v, float):
        return "–" if not np.isfinite(v) else f"{v:.3g}" if abs(v) < 1 else f"{v:.1f}"
    return str(v)


def _write_table(out: Path, stem: str, rows: list[dict], title: str) -> None:
    if not rows:
        return
    keys = list(dict.fromkeys(k for row in rows for k in row))
    lines = [
        f"# {title}",
        "",
        "Columns `ours_*` are measured by this run; `paper_*` are the IRL-TP",
        "paper's published values (a different, unpublished simulator): compare rankings and",
        "ratios, not absolute values.",
        "",
        "| " + " | ".join(keys) + " |",
        "|" + "---|" * len(keys),
    ]
    lines += ["| " + " | ".join(_fmt(row.get(k, "")) for k in keys) + " |" for row in rows]
    atomic_write_text(out / f"{stem}.md", "\n".join(lines) + "\n")
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=keys)
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(out / f"{stem}.csv", buf.getvalue())
    atomic_write_json(out / f"{stem}.json", rows)


def _plot_fig4(out: Path, results: dict[str, MethodResult]) -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    from irltp_lite.viz.mpl import plot_learning_curves

    curves = {n: np.asarray(r.task_returns) for n, r in results.items() if len(r.task_returns) > 1}
    if not curves:
        return
    ax = plot_learning_curves(
        curves, window=10, xlabel="training episode", ylabel="task reward (ours)"
    )
    ax.set_title("Fig. 4 (ours): task reward during training")
    atomic_write(out / "fig4.png", lambda f: ax.figure.savefig(f, format="png", dpi=100))


def _plot_fig5(out: Path, results: dict[str, MethodResult]) -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    names = [n for n in FIG5_METHODS if n in results and results[n].fig5]
    if not names:
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    width = 0.8 / len(names)
    x = np.arange(len(FIG5_DENSITIES))
    for i, n in enumerate(names):
        for ax, key in zip(axes, ("corridor_time", "safe_area"), strict=True):
            ax.bar(x + i * width, [results[n].fig5[d][key] for d in FIG5_DENSITIES], width, label=n)
    for ax, label in zip(axes, ("corridor time (s)", "safe corridor area (m²)"), strict=True):
        ax.set_xticks(x + 0.4 - width / 2, FIG5_DENSITIES)
        ax.set_ylabel(label)
    axes[0].legend()
    fig.suptitle("Fig. 5 (ours)")
    atomic_write(out / "fig5.png", lambda f: fig.savefig(f, format="png", dpi=100))
    plt.close(fig)


def _versions() -> dict[str, str]:
    import importlib.metadata as md

    names = ("irltp_lite", "numpy", "scipy", "torch", "gymnasium", "stable-baselines3", "pymunk")
    out = {"python": platform.python_version()}
    for n in names:
        try:
            out[n] = md.version(n)
        except md.PackageNotFoundError:
            out[n] = "not installed"
    return out


def reproduce(
    cfg: ReproduceConfig,
    out: str | Path,
    *,
    progress: bool = True,
    log: Callable[[str], None] = print,
) -> dict[str, MethodResult]:
    """Run the reproduction and write its tables and figures into ``out`` (created if needed)."""
    from irltp_lite.experts import generate_experts

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    s = cfg.setup
    log(f"experts: {s.n_scenarios} demonstrations in {s.shape} {s.density} worlds")
    demos = generate_experts(s.n_scenarios, s.shape, s.density, s.seed, progress=progress)
    trained = _train_all(cfg, demos, progress=progress)
    scenarios = eval_scenarios(cfg.eval_config())
    probe = _probe_observations(trained)
    results = {}
    for name, tm in trained.items():
        log(f"evaluate: {name}")
        results[name] = _score(name, tm, cfg, scenarios, probe.get(name))
        if name in FIG5_METHODS:
            _fig5(results[name], tm, cfg)
    _write_table(out, "table1", _rows(results, 1), "Table 1: our measurements beside the paper's")
    _write_table(out, "table2", _rows(results, 2), "Table 2: our measurements beside the paper's")
    atomic_write_json(
        out / "fig5.json",
        {n: r.fig5 for n, r in results.items() if r.fig5}
        | {"paper_time": paper.PAPER_FIG5_TIME, "paper_area": paper.PAPER_FIG5_AREA},
    )
    ratios = reward_ratios(results, cfg.first_episodes)
    atomic_write_json(
        out / "reward_ratios.json", {"ours": ratios, "paper": paper.PAPER_REWARD_RATIO}
    )
    _plot_fig4(out, results)
    _plot_fig5(out, results)
    config = {
        "config": asdict(cfg),
        "train_seeds": s.train_seeds().tolist(),
        "eval_seeds": [int(sc.seed) for sc in scenarios],
        "versions": _versions(),
        "seconds": time.perf_counter() - t0,
    }
    atomic_write_json(out / "config.json", config)
    log(f"done in {config['seconds']:.0f} s: {out}")
    return results


def _probe_observations(trained: dict[str, TrainedMethod]) -> dict[str, np.ndarray]:
    """One real observation per control policy, from its own evaluation environment."""
    from irltp_lite.world import make_scenario

    probes = {}
    for name, tm in trained.items():
        make_env = getattr(tm.method, "make_env", None)
        if tm.predict_one is None or make_env is None:
            continue
        env = make_env(make_scenario((6, 6, 3), "simple", 0), EvalConfig(shape=(6, 6, 3)))
        probes[name] = env.reset(seed=0)[0]
    return probes


def with_methods(cfg: ReproduceConfig, methods: Sequence[str]) -> ReproduceConfig:
    """``cfg`` restricted to ``methods``."""
    return replace(cfg, methods=tuple(methods))
