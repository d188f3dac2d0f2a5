import math

import numpy as np
import pytest

from fql_sim.trace import _fit, _meet, _rdp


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
