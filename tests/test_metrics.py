"""Metrics on hand-computed episodes."""

import numpy as np
import pytest

from irltp_lite.errors import InvalidInputError
from irltp_lite.metrics import (
    Episode,
    bootstrap_ci,
    convergence_episode,
    corridor_cells,
    instability,
    smoothness,
    summarize,
    trajectory_length,
)
from irltp_lite.world import HexWorld


def test_length_instability_smoothness_by_hand():
    square = np.array([[0, 0, 0], [3, 0, 0], [3, 4, 0], [0, 4, 0]], float)
    assert trajectory_length(square) == pytest.approx(10.0)
    assert instability(square) == pytest.approx(np.pi / 2)  # two right-angle turns
    straight = np.linspace([0, 0, 0], [10, 5, 2], 11)
    assert instability(straight) == pytest.approx(0.0, abs=1e-7)
    # hovering steps carry no heading and do not count as turns
    hover = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0], [2, 0, 0]], float)
    assert instability(hover) == pytest.approx(0.0, abs=1e-7)
    acts = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0], [1, 1, 0]], float)
    assert smoothness(acts) == pytest.approx(2 / 3)


def test_convergence_episode():
    flags = np.r_[np.zeros(50), np.ones(100)]
    # moving average over 20 reaches >= 0.9 once 18 of the last 20 succeed: ends at episode 68
    assert convergence_episode(flags) == 68
    # a late dip below 90 % of the final rate moves the convergence point past it
    late = flags.copy()
    late[120:125] = 0
    assert convergence_episode(late) > 125
    assert convergence_episode(np.zeros(40)) == 40  # never learns
    assert convergence_episode([1, 1, 1]) == 3  # fewer episodes than the window


def test_bootstrap_interval():
    rng = np.random.default_rng(0)
    flags = rng.random(400) < 0.8
    lo, hi = bootstrap_ci(flags)
    assert lo < flags.mean() < hi
    assert hi - lo == pytest.approx(2 * 1.96 * np.sqrt(0.8 * 0.2 / 400), rel=0.25)
    assert bootstrap_ci(flags) == bootstrap_ci(flags)  # seeded


def test_corridor_cells_brute_force():
    world = HexWorld.from_obstacles((5, 5, 1), [[2, 2, 0], [0, 4, 0]])
    table = world.neighbor_table
    rng = np.random.default_rng(1)
    clearance = rng.integers(0, 3, world.n_cells).astype(float)
    clearance[world.occupancy.reshape(-1)] = -1
    traj = world.index(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 1, 0]]))
    got = corridor_cells(traj, clearance, table, d_safe=1.0)
    # brute force: candidates = trajectory + neighbours, safe ones, connected to safe trajectory cells
    cand = set(traj.tolist()) | {int(t) for s in traj for t in table[s] if t >= 0}
    safe = {c for c in cand if clearance[c] >= 1.0}
    keep = {int(s) for s in traj if s in safe}
    grew = True
    while grew:
        new = {int(t) for s in keep for t in table[s] if t in safe} - keep
        keep |= new
        grew = bool(new)
    assert set(got.tolist()) == keep


def _episode(success, collided, n=5):
    pos = np.linspace([0, 0, 0], [n, 0, 0], n + 1)
    return Episode(pos, np.zeros((n, 3)), np.full(n + 1, 2.0), 10.0 * n, 0.1, success, collided)


def test_summarize_counts_success_and_collisions():
    eps = [
        _episode(True, False),
        _episode(True, False, 7),
        _episode(False, True),
        _episode(False, False),
    ]
    s = summarize(eps)
    assert s["success_rate"] == 0.5
    assert s["collisions_per_100"] == 25.0
    assert s["trajectory_length"] == pytest.approx(6.0)  # successful episodes only
    assert s["flight_time"] == pytest.approx(0.6)
    assert s["energy"] == pytest.approx(60.0)
    assert s["min_distance"] == pytest.approx(2.0)
    with pytest.raises(InvalidInputError):
        summarize([])
