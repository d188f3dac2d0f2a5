"""Continuous motion: strides, turns and contact of the disc, and rays from any point."""

import math

import numpy as np
import pytest

from fql_sim.config import WorldConfig
from fql_sim.maps import WorldMap, with_walls
from fql_sim.motion import MOTIONS, motion
from fql_sim.rays import X_FACE, Y_FACE, cast
from fql_sim.world import GridWorld
from fql_sonar import Action


def world(grid, **overrides):
    cfg = WorldConfig(**{**motion('continuous'), **overrides})
    return GridWorld(cfg, seed=0, world_map=WorldMap(with_walls(grid), cfg))


def test_the_continuous_mode_takes_the_gaits_sizes():
    from cr6_driver.gait import GaitConfig  # the driver is the source of these numbers

    assert MOTIONS['continuous']['stride_m'] == GaitConfig.stride_m
    assert MOTIONS['continuous']['turn_deg'] == GaitConfig.turn_deg


def test_rays_from_any_point():
    grid = np.zeros((10, 10))
    grid[:, 9] = 1  # a wall whose face is at u = 9
    dist, kind = cast(grid, [2.3, 2.3, 4.0], [4.7, 4.7, 2.0], np.radians([0.0, 30.0, 90.0]), 20)
    assert dist[0] == pytest.approx(6.7) and kind[0] == X_FACE
    assert dist[1] == pytest.approx(6.7 / math.cos(math.radians(30))) and kind[1] == X_FACE
    assert math.isinf(dist[2])  # north, nothing (no border walls in this grid)
    dist, kind = cast(with_walls(grid), [4.0], [2.0], np.radians([90.0]), 20)
    assert dist[0] == pytest.approx(7.0) and kind[0] == Y_FACE  # the top wall's face at v = 9


def test_a_stride_moves_the_disc_along_its_heading():
    w = world(np.zeros((9, 9)))
    w.set_pose(0.3, 0.4, math.radians(30))
    w.step(Action.FORWARD)
    np.testing.assert_allclose(w.xy, [0.3 + 0.04 * math.cos(math.radians(30)),
                                      0.4 + 0.04 * math.sin(math.radians(30))], rtol=1e-12)
    w.step(Action.TURN_LEFT)
    assert w.theta == pytest.approx(math.radians(45))
    assert w.heading == 3  # the heading index follows the pose: 45 / 15
    for _ in range(4):
        w.step(Action.TURN_RIGHT)
    assert w.theta == pytest.approx(math.radians(360 - 15))
    assert w.heading == 23


def test_the_disc_stops_at_contact_and_the_front_reads_zero():
    grid = np.zeros((9, 9))
    grid[:, 6] = 1  # a wall whose face is at x = 0.6 m
    w = world(grid)
    w.set_pose(0.45, 0.45, 0.0)
    obs, _, term, _, info = w.step(Action.FORWARD)  # centre at 0.49: 0.11 from the face
    assert not term and obs[1] == pytest.approx(0.11)
    obs, _, term, _, _ = w.step(Action.FORWARD)  # 0.53: 0.07, still more than the radius
    assert not term and obs[1] == pytest.approx(0.07)
    obs, reward, term, _, info = w.step(Action.FORWARD)  # 0.57 would leave 0.03 < 0.05
    assert term and info['collision'] and obs[1] == 0.0 and reward == -100.0
    assert w.xy[0] == pytest.approx(0.53)  # it did not move


def test_readings_change_within_a_cell():
    grid = np.zeros((9, 9))
    grid[:, 6] = 1
    w = world(grid)
    a = w.set_pose(0.41, 0.45, 0.0)[1]
    b = w.set_pose(0.48, 0.45, 0.0)[1]
    assert a == pytest.approx(0.19) and b == pytest.approx(0.12)  # one cell, two readings


def test_a_pose_on_an_obstacle_is_refused():
    grid = np.zeros((9, 9))
    grid[4, 4] = 1
    w = world(grid)
    with pytest.raises(ValueError, match='overlaps an obstacle'):
        w.set_pose(0.38, 0.45, 0.0)  # 2 cm from the obstacle's face, radius 5 cm


def test_move_takes_any_motion():
    w = world(np.zeros((9, 9)))
    w.set_pose(0.45, 0.45, 0.0)
    obs, collided = w.move(0.013, math.radians(7.0))
    assert not collided
    assert w.theta == pytest.approx(math.radians(7.0))
    assert w.xy[0] == pytest.approx(0.45 + 0.013 * math.cos(math.radians(7.0)))


def test_bad_motion_settings_are_refused():
    with pytest.raises(ValueError, match='motion must be one of'):
        WorldConfig(motion='hover')
    with pytest.raises(ValueError, match='stride_m'):
        WorldConfig(motion='continuous', stride_m=0.5)
    with pytest.raises(KeyError, match='motion must be one of'):
        motion('hover')


def test_continuous_starts_keep_a_free_ring_around_the_robot():
    grid = np.zeros((10, 10))
    grid[4, 4] = 1
    w = world(grid)  # walls on the border: rows and columns 1..8 free but (4, 4)
    starts = {tuple(int(v) for v in c) for c in w.map.start_cells}
    assert starts == {(i, j) for i in range(2, 8) for j in range(2, 8)} - {
        (i, j) for i in (3, 4, 5) for j in (3, 4, 5)}
    for seed in range(20):
        w.reset(seed=seed)
        assert w.cell in starts
