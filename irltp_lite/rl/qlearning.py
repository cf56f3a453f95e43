"""Tabular Q-learning (Watkins & Dayan 1992) on one hex scenario, the Q-learning row of Table 1.

State = the UAV's cell of `HexNav3DDiscrete-v0` (flat index ``world.index(cell)``), action = one
of the 8 hex moves. The update is the one-step off-policy TD rule

    Q(s, a) ← Q(s, a) + lr · (r + γ (1 − terminated) max_a' Q(s', a') − Q(s, a)),

with ε-greedy exploration decayed linearly over the episodes. A table over cells knows nothing
of other worlds, so it is learnt per scenario (see `irltp_lite.experiments.baselines.rl_methods.train_qlearning`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from irltp_lite.errors import InvalidInputError
from irltp_lite.geo.hexgrid import N_MOVES
from irltp_lite.geo.world import HexWorld


@dataclass(frozen=True)
class QLearningConfig:
    """Hyper-parameters of tabular Q-learning."""

    episodes: int = 300
    """Episodes of training (each from the scenario's start)."""
    lr: float = 0.5
    """Step size of the TD update (moves are deterministic, so a large one is safe)."""
    gamma: float = 1.0
    """Discount. 1: the episodic return of the hand-made reward is then
    ``d_0/scale − step_cost·T + goal_bonus`` on success, so its optimum is a shortest path."""
    epsilon_start: float = 1.0
    """ε of the first episode."""
    epsilon_end: float = 0.05
    """ε after the decay."""
    decay_fraction: float = 0.7
    """Fraction of the episodes over which ε falls linearly from start to end."""
    seed: int = 0
    """Seed of the exploration."""

    def __post_init__(self) -> None:
        if self.episodes < 1:
            raise InvalidInputError(f"QLearningConfig.episodes must be >= 1, got {self.episodes}")
        if not 0.0 < self.lr <= 1.0 or not 0.0 <= self.gamma <= 1.0:
            raise InvalidInputError(
                f"QLearningConfig: lr must lie in (0, 1] and gamma in [0, 1], got {self.lr}, "
                f"{self.gamma}"
            )
        if not 0.0 <= self.epsilon_end <= self.epsilon_start <= 1.0:
            raise InvalidInputError("QLearningConfig: need 0 <= epsilon_end <= epsilon_start <= 1")
        if not 0.0 < self.decay_fraction <= 1.0:
            raise InvalidInputError("QLearningConfig.decay_fraction must lie in (0, 1]")

    def epsilon(self, episode: int) -> float:
        """ε of episode ``episode`` (0-based)."""
        frac = min(1.0, episode / max(1.0, self.decay_fraction * self.episodes))
        return self.epsilon_start + frac * (self.epsilon_end - self.epsilon_start)


@dataclass
class QLearningResult:
    """The learnt table ``q`` ``(n_cells, 8)`` and per-episode returns, successes and lengths."""

    q: np.ndarray
    returns: list[float] = field(default_factory=list)
    successes: list[bool] = field(default_factory=list)
    lengths: list[int] = field(default_factory=list)


def q_learning(
    env,
    config: QLearningConfig = QLearningConfig(),
    *,
    reset_options: dict | None = None,
    max_env_steps: int | None = None,
) -> QLearningResult:
    """Learn Q over the cells of the scenario that ``env.reset(options=reset_options)`` gives.

    Args:
        env: a `HexNav3DDiscreteEnv` (or a wrapper of one) whose resets all give the same
            scenario (fixed world/start/goal, or a ``scenario_seed`` in ``reset_options``).
        config: hyper-parameters.
        reset_options: passed to every ``reset``.
        max_env_steps: stop early once this many env steps are taken (``None``: no limit).

    Returns:
        `QLearningResult`; ``q[s, a]`` for flat cell index ``s``.
    """
    rng = np.random.default_rng(config.seed)
    _, info = env.reset(seed=int(rng.integers(2**31)), options=reset_options)
    world = env.unwrapped.scenario.world
    cols, rows, levels = world.shape
    q = [[0.0] * N_MOVES for _ in range(world.n_cells)]  # Python lists: cheap scalar updates
    result = QLearningResult(np.zeros((world.n_cells, N_MOVES)))
    lr, gamma, steps = config.lr, config.gamma, 0

    def state(cell) -> int:
        c, r, lv = cell.tolist()
        return (c * rows + r) * levels + lv

    for episode in range(config.episodes):
        if episode:
            _, info = env.reset(options=reset_options)
        s, eps, ret, done, length = state(info["cell"]), config.epsilon(episode), 0.0, False, 0
        explore = rng.random(4096) < eps  # ε-draws and random moves in blocks (one call each)
        moves = rng.integers(N_MOVES, size=4096)
        while not done:
            row = q[s]
            a = int(moves[length % 4096]) if explore[length % 4096] else row.index(max(row))
            _, reward, terminated, truncated, info = env.step(a)
            s2 = state(info["cell"])
            target = reward if terminated else reward + gamma * max(q[s2])
            row[a] += lr * (target - row[a])  # the TD update
            s, ret, length, steps = s2, ret + reward, length + 1, steps + 1
            done = terminated or truncated
            if max_env_steps is not None and steps >= max_env_steps:
                break
        result.returns.append(ret), result.successes.append(bool(info["success"]))
        result.lengths.append(length)
        if max_env_steps is not None and steps >= max_env_steps:
            break
    result.q = np.array(q)
    return result


def greedy_cells(
    q: np.ndarray, world: HexWorld, start: np.ndarray, goal: np.ndarray, *, max_moves: int
) -> tuple[np.ndarray, bool]:
    """Follow ``argmax_a q[s, a]`` from ``start`` on ``world``'s moves.

    Stops at ``goal``, at an invalid move, at a revisited cell (a loop: the greedy policy is
    deterministic) or after ``max_moves``.

    Returns:
        ``(cells (K, 3), collided)``: cells visited, start first; ``collided`` is True when the
        greedy move left the free cells.
    """
    table = world.neighbor_table
    s, g = int(world.index(np.asarray(start))), int(world.index(np.asarray(goal)))
    path, seen = [s], {s}
    collided = False
    for _ in range(max_moves):
        if s == g:
            break
        nxt = int(table[s, int(np.argmax(q[s]))])
        if nxt < 0:
            collided = True
            break
        if nxt in seen:
            break
        path.append(nxt), seen.add(nxt)
        s = nxt
    return world.cell(np.array(path)), collided
