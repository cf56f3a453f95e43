"""The evaluation harness: held-out seeds, identical numbers for identical seeds, every
heuristic baseline end to end."""

import numpy as np
import pytest

from irltp_lite.demos.experts import scenario_seeds
from irltp_lite.errors import InvalidInputError
from irltp_lite.experiments.baselines.heuristic import heuristic_methods
from irltp_lite.experiments.evaluate import (
    EvalConfig,
    PlannerMethod,
    corridor_area,
    eval_scenarios,
    eval_seeds,
    evaluate,
    fly_waypoints,
)
from irltp_lite.geo.world import HexWorld, Scenario

CFG = EvalConfig(shape=(6, 6, 3), episodes=4, seed=1)


def test_eval_seeds_are_held_out_and_repeatable():
    train = scenario_seeds(500, 0)
    seeds = eval_seeds(EvalConfig(episodes=200), exclude=train)
    assert len(seeds) == 200 and not np.isin(seeds, train).any()
    np.testing.assert_array_equal(seeds, eval_seeds(EvalConfig(episodes=200), exclude=train))
    assert not np.array_equal(eval_seeds(EvalConfig(seed=1)), eval_seeds(EvalConfig(seed=2)))


@pytest.mark.parametrize("name", ["greedy", "astar", "rrt_star", "mip", "dp"])
def test_every_heuristic_runs_end_to_end(name):
    method = heuristic_methods(rrt_iterations=300)[name]
    episodes, summary = evaluate(method, CFG)
    assert len(episodes) == CFG.episodes
    assert summary["success_rate"] > 0.5
    assert summary["collisions_per_100"] <= 50
    for ep in episodes:
        assert ep.plan_seconds > 0 and ep.corridor_area >= 0
        assert len(ep.clearances) == len(ep.positions)


def test_identical_seeds_give_identical_numbers():
    method = heuristic_methods(rrt_iterations=200)["rrt_star"]  # the randomised one
    _, a = evaluate(method, CFG)
    _, b = evaluate(method, CFG)
    timing = {"corridor_time"}
    assert {k: v for k, v in a.items() if k not in timing} == {
        k: v for k, v in b.items() if k not in timing
    }


def test_a_method_without_a_path_fails_cleanly():
    from irltp_lite.errors import NoPathError

    def nothing(world, start, goal):
        raise NoPathError("no path")

    episodes, summary = evaluate(PlannerMethod("none", nothing), CFG)
    assert summary["success_rate"] == 0.0 and summary["collisions_per_100"] == 0.0
    assert all(ep.n_steps == 0 for ep in episodes)


def test_flying_into_an_obstacle_is_a_collision():
    world = HexWorld.from_obstacles((5, 1, 1), [[2, 0, 0]])
    sc = Scenario(world, np.array([0, 0, 0]), np.array([4, 0, 0]))
    straight = world.layout.cell_to_point(np.array([[0, 0, 0], [4, 0, 0]]))
    ep = fly_waypoints(sc, straight, plan_seconds=0.0, cfg=EvalConfig(shape=(5, 1, 1)))
    assert ep.collided and not ep.success


def test_corridor_area_counts_safe_cells_next_to_the_flight():
    world = HexWorld.empty((6, 6, 1))
    points = world.layout.cell_to_point(np.array([[2, 2, 0], [3, 2, 0]]))
    # no obstacles: every cell within one move of the two visited cells is safe
    nbrs = {
        tuple(c) for cell in ([2, 2, 0], [3, 2, 0]) for c in world.layout.neighbors(np.array(cell))
    }
    nbrs = {c for c in nbrs if world.is_free(np.array(c))} | {(2, 2, 0), (3, 2, 0)}
    assert corridor_area(world, points, d_safe=2) == pytest.approx(
        len(nbrs) * world.layout.hex_area
    )


def test_bad_config():
    with pytest.raises(InvalidInputError, match="episodes"):
        EvalConfig(episodes=0)
    with pytest.raises(InvalidInputError, match="preset"):
        EvalConfig(density="crowded")
    assert len(eval_scenarios(CFG)) == CFG.episodes
