"""Tabular hex MDPs: next-state arrays, slip transitions, absorbing goal, features, stacking."""

from __future__ import annotations

import numpy as np
import pytest

from irltp_lite.errors import InvalidInputError
from irltp_lite.geo.hexgrid import MOVE_NAMES, HexLayout
from irltp_lite.geo.mdp import TabularMDP, hex_goal_features, stack_mdps, trajectory_from_cells
from irltp_lite.geo.world import HexWorld, bfs_distances


def small_world(offset: str = "odd-q") -> HexWorld:
    occ = np.zeros((4, 3, 2), dtype=bool)
    occ[1, 1, 0] = occ[2, 0, 1] = True
    return HexWorld(occ, HexLayout(offset=offset))


def test_from_world_next_states_and_masks():
    world = small_world()
    goal, start = np.array([3, 2, 1]), np.array([0, 0, 0])
    mdp = TabularMDP.from_world(world, goal, start=start)
    table = world.neighbor_table
    assert mdp.n_states == world.n_cells and mdp.n_actions == len(MOVE_NAMES) == 8
    np.testing.assert_array_equal(mdp.valid, table >= 0)
    np.testing.assert_array_equal(mdp.next_state[mdp.valid], table[table >= 0])
    own = np.broadcast_to(np.arange(world.n_cells)[:, None], table.shape)
    np.testing.assert_array_equal(mdp.next_state[~mdp.valid], own[~mdp.valid])
    assert mdp.terminal.sum() == 1 and mdp.terminal[world.index(goal)]
    assert mdp.start_dist.sum() == 1 and mdp.start_dist[world.index(start)] == 1
    obstacle = world.index(np.array([1, 1, 0]))
    assert mdp.absorbing[obstacle] and not mdp.valid[obstacle].any()
    # literal move: (0,0,0) "up" goes to (0,0,1)
    assert mdp.next_state[world.index(start), MOVE_NAMES.index("up")] == world.index([0, 0, 1])
    assert mdp.is_deterministic and mdp.transition_next.shape == (world.n_cells, 8, 1)
    with pytest.raises(ValueError):
        mdp.valid[0, 0] = False  # read-only


@pytest.mark.parametrize("slip", [0.1, 0.5, 1.0])
def test_slip_transitions_sum_to_one_and_stay_on_valid_neighbours(slip):
    world = small_world()
    mdp = TabularMDP.from_world(world, np.array([3, 2, 1]), slip=slip)
    prob, nxt = mdp.transition_prob, mdp.transition_next
    np.testing.assert_allclose(prob.sum(axis=2), 1.0)
    assert (prob >= 0).all()
    s = world.index(np.array([0, 1, 0]))
    n_valid = mdp.valid[s].sum()
    for a in np.flatnonzero(mdp.valid[s]):
        succ = nxt[s, a][prob[s, a] > 0]
        assert set(succ) <= set(mdp.next_state[s, mdp.valid[s]])
        p_intended = prob[s, a][nxt[s, a] == mdp.next_state[s, a]].sum()
        assert p_intended == pytest.approx(1 - slip + slip / n_valid)


def test_bad_inputs_raise():
    world = small_world()
    with pytest.raises(InvalidInputError, match="goal"):
        TabularMDP.from_world(world, np.array([1, 1, 0]))  # an obstacle
    with pytest.raises(InvalidInputError, match="slip"):
        TabularMDP.from_world(world, np.array([3, 2, 1]), slip=1.5)
    with pytest.raises(InvalidInputError):
        TabularMDP(np.zeros((2, 3)), np.ones((2, 2), bool), np.zeros(2), np.zeros(2))
    with pytest.raises(InvalidInputError, match="out of range"):
        TabularMDP(np.full((2, 1), 5), np.ones((2, 1), bool), np.zeros(2), np.zeros(2))


def test_goal_features_mark_optimal_moves_and_their_pairs():
    world = small_world("axial")
    goal = np.array([3, 2, 1])
    state, s_names, sa, sa_names = hex_goal_features(world, goal)
    assert state.shape == (world.n_cells, len(s_names)) and sa.shape[2] == len(sa_names)
    assert sa.shape == (world.n_cells, 8, 8 + 3 + 3 + 64)
    dist = bfs_distances(world, goal)
    table = world.neighbor_table
    s = world.index(np.array([0, 0, 0]))
    optimal = (table[s] >= 0) & (dist[np.maximum(table[s], 0)] == dist[s] - 1)
    assert optimal.any()
    np.testing.assert_array_equal(state[s, -8:], optimal)
    np.testing.assert_array_equal(sa[s, :, sa_names.index("bfs_change_-1")], optimal)
    pairs = sa[s, :, 14:].reshape(8, 8, 8)  # [a, a', b]
    for a in range(8):
        expect = np.zeros((8, 8))
        if optimal[a]:
            expect[a] = optimal
        np.testing.assert_array_equal(pairs[a], expect)
    assert np.all(sa[~(table >= 0)] == 0)  # invalid moves carry no features
    assert state[s, s_names.index("bfs_dist")] == dist[s] / 10


def test_trajectory_from_cells_round_trip_and_rejects_jumps():
    world = small_world("axial")
    path = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 1], [1, 1, 1]])
    states, actions = trajectory_from_cells(world, path)
    np.testing.assert_array_equal(states, world.index(path))
    names = [MOVE_NAMES[a] for a in actions]
    assert names == ["+q", "up", "+r"]
    with pytest.raises(InvalidInputError, match="step 0"):
        trajectory_from_cells(world, np.array([[0, 0, 0], [2, 0, 0]]))
    with pytest.raises(InvalidInputError, match="obstacle"):
        trajectory_from_cells(world, np.array([[0, 1, 0], [1, 1, 0]]))


def test_stack_mdps_is_block_diagonal():
    w1, w2 = small_world(), HexWorld.empty((2, 2, 1))
    m1 = TabularMDP.from_world(w1, np.array([3, 2, 1]), start=np.array([0, 0, 0]))
    m2 = TabularMDP.from_world(w2, np.array([1, 1, 0]), start=np.array([0, 0, 0]))
    stacked, offsets = stack_mdps([m1, m2])
    assert offsets.tolist() == [0, m1.n_states, m1.n_states + m2.n_states]
    np.testing.assert_array_equal(stacked.next_state[offsets[1] :], m2.next_state + offsets[1])
    assert stacked.terminal.sum() == 2 and stacked.start_dist.sum() == 2
    assert stacked.state_action_features.shape[0] == stacked.n_states
    with pytest.raises(InvalidInputError):
        stack_mdps([m1, TabularMDP.from_world(w2, np.array([1, 1, 0]), slip=0.2)])


def test_from_case_uses_the_loader(dataset_path):
    from irltp_lite.datasets import load_cases

    case = load_cases(f"{dataset_path}:0-0", layout="axial").cases[0]
    mdp = TabularMDP.from_case(case)
    states, actions = trajectory_from_cells(case.world, case.path)
    assert mdp.terminal[states[-1]] and mdp.start_dist[states[0]] == 1
    assert mdp.valid[states[:-1], actions].all()
