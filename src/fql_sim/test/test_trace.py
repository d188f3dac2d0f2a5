import math

import numpy as np
import pytest

from fql_sim.trace import _fit, _meet, _rdp, _wall_ends, wall_segments


def test_a_run_along_a_row_or_a_column_fits_its_axis_exactly():
    row = np.array([[2.0, 5.0], [3.0, 5.0], [4.0, 5.0], [7.0, 5.0]])
    assert _fit(row).tolist() == [4.0, 5.0, 1.0, 0.0]
    assert _fit(row[:, ::-1].copy()).tolist() == [5.0, 4.0, 0.0, 1.0]


@pytest.mark.parametrize('seed', range(5))
def test_a_fit_is_the_least_squares_line(seed):
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0, math.pi)
    t = rng.uniform(-5, 5, 12)
    run = np.column_stack([1 + t * math.cos(angle), 2 + t * math.sin(angle)])
    run += rng.normal(0, 0.1, run.shape)
    cx, cy, ux, uy = _fit(run)
    assert (cx, cy) == pytest.approx(tuple(run.mean(axis=0)), abs=1e-12)
    axis = np.linalg.svd(run - run.mean(axis=0))[2][0]
    assert abs(ux * axis[1] - uy * axis[0]) < 1e-12  # parallel: either sign
    assert math.hypot(ux, uy) == pytest.approx(1.0, abs=1e-15)


def test_rdp_keeps_a_staircase_within_the_tolerance_as_one_run_and_a_spike_beyond_it():
    stairs = np.array([[0, 0], [1, 0], [1, 1], [2, 1], [2, 2], [3, 2], [3, 3]], float)
    keep = np.zeros(len(stairs), bool)
    _rdp(stairs, 0, len(stairs) - 1, 1.0, keep)
    assert np.flatnonzero(keep).tolist() == [0, 6]
    spike = np.array([[0, 0], [1, 0], [2, 3], [3, 0], [4, 0]], float)
    keep = np.zeros(len(spike), bool)
    _rdp(spike, 0, 4, 1.0, keep)
    assert np.flatnonzero(keep).tolist() == [0, 2, 4]  # its flanks 0.83 off the chords


def test_lines_meet_where_they_cross_and_not_when_near_parallel_or_far():
    across = np.array([0.0, 0.0, 1.0, 0.0])  # the x axis
    up = np.array([3.0, 1.0, 0.0, 1.0])  # the line x = 3
    assert _meet(across, up, np.array([3.5, 0.5]), 1.0).tolist() == [3.0, 0.0]
    nearly = np.array([0.0, 1.0, math.cos(0.05), math.sin(0.05)])
    assert _meet(across, nearly, np.array([9.0, 9.0]), 1.0).tolist() == [9.0, 9.0]
    assert _meet(across, up, np.array([6.0, 0.0]), 1.0).tolist() == [6.0, 0.0]  # 3 off


@pytest.mark.parametrize('length', [3, 6, 20])
def test_a_one_cell_wall_that_ends_keeps_its_faces_on_the_axis(length):
    # A room's wall at a doorway: one cell thick, free round its end. Straightened across
    # its end, its far face leaned 10.6 degrees for a 6-cell stub.
    blocked = np.zeros((30, 30), bool)
    blocked[:length, 12] = True  # from the room's bottom wall up into the room
    segments = wall_segments(blocked)
    assert sorted(segments.tolist()) == sorted([
        [0.0, 0.0, 12.0, 0.0], [12.0, 0.0, 12.0, length], [12.0, length, 13.0, length],
        [13.0, length, 13.0, 0.0], [13.0, 0.0, 30.0, 0.0], [30.0, 0.0, 30.0, 30.0],
        [30.0, 30.0, 0.0, 30.0], [0.0, 30.0, 0.0, 0.0]])


def test_the_ends_found_are_a_walls_and_a_slots_not_a_staircases_or_a_bumps():
    # Corners of an open path, closed by the loop's wrap: a wall end (up 3, across 1,
    # down 3) and, after it, a one-cell bump with one-cell sides.
    path = [(0, 0), (0, 1), (0, 2), (0, 3), (1, 3), (1, 2), (1, 1), (1, 0), (2, 0), (3, 0),
            (3, -1), (4, -1), (4, 0), (5, 0), (6, 0), (6, -4), (0, -4)]
    closed = zip(path, path[1:] + path[:1], strict=True)
    points = np.array([p for a, b in closed for p in _unit(a, b)], float)
    ends = _wall_ends(points)
    assert [tuple(p) for p in points[ends].astype(int).tolist()] == [(0, 3), (1, 3)]


def _unit(a, b):
    """The grid corners from a up to b, not b: a loop walks its boundary a cell a step."""
    n = max(abs(b[0] - a[0]), abs(b[1] - a[1]))
    return [(a[0] + k * (b[0] - a[0]) // n, a[1] + k * (b[1] - a[1]) // n) for k in range(n)]


def test_a_room_with_a_block_traces_its_outer_walls_then_the_blocks_free_cells_on_the_left():
    blocked = np.zeros((4, 5), bool)
    blocked[1, 1] = True
    assert wall_segments(blocked, tolerance=0.0).tolist() == [
        [5, 4, 0, 4], [0, 4, 0, 0], [0, 0, 5, 0], [5, 0, 5, 4],
        [1, 2, 2, 2], [2, 2, 2, 1], [2, 1, 1, 1], [1, 1, 1, 2]]


def test_two_blocks_touching_at_a_corner_are_one_loop_that_keeps_to_its_free_cells():
    blocked = np.zeros((4, 4), bool)
    blocked[1, 1] = blocked[2, 2] = True
    assert wall_segments(blocked, tolerance=0.0).tolist()[4:] == [
        [3, 3, 3, 2], [3, 2, 2, 2], [2, 2, 2, 1], [2, 1, 1, 1],
        [1, 1, 1, 2], [1, 2, 2, 2], [2, 2, 2, 3], [2, 3, 3, 3]]
