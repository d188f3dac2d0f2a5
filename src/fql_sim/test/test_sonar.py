"""The sonar model: every effect against hand-computed values."""

import math

import numpy as np
import pytest

from fql_sim.config import WorldConfig
from fql_sim.maps import WorldMap, with_walls
from fql_sim.rays import CORNER, X_FACE, Y_FACE, incidence_deg, ray_hits
from fql_sim.sonar import SONAR_PRESETS, FaultDraws, add_faults, preset, quantise
from fql_sim.world import GridWorld

EAST, NORTH_EAST, NORTH = 0, 1, 2


def world(grid, **overrides):
    cfg = WorldConfig(**overrides)
    return GridWorld(cfg, seed=0, world_map=WorldMap(with_walls(grid), cfg))


def test_hit_kinds_tell_faces_from_corners():
    grid = np.zeros((9, 9))
    grid[:, 8] = 1  # a long wall east
    grid[0, :] = 1  # and south: they meet in a corner at (0, 8)
    dist, kind = ray_hits(grid, np.radians([0.0, 45.0, -45.0, 90.0]), 20)
    assert (dist[0, 4, 4], kind[0, 4, 4]) == (3.5, X_FACE)  # head-on into the east wall
    assert math.isinf(dist[3, 4, 4])  # north: no wall there
    # 45 degrees up-right from (4, 4) meets the east wall through a grid point where the
    # wall goes on: still a flat face, not a corner.
    assert kind[1, 4, 4] == X_FACE and dist[1, 4, 4] == pytest.approx(3.5 * math.sqrt(2))
    # 45 degrees down-right from (4, 4) runs into the corner where the two walls meet.
    assert kind[2, 4, 4] == CORNER


def test_incidence_of_a_face_and_of_a_corner():
    angles = np.radians([0.0, 30.0, 45.0, 60.0])
    kinds = np.array([X_FACE, X_FACE, Y_FACE, CORNER])
    np.testing.assert_allclose(incidence_deg(angles, kinds), [0.0, 30.0, 45.0, 0.0],
                               atol=1e-9)


def test_a_wall_head_on_echoes_and_past_the_threshold_it_does_not():
    grid = np.zeros((9, 9))
    grid[:, 7] = 1  # a smooth wall east of (4, 4)
    w = world(grid, specular_deg=30.0)
    assert w.place((4, 4), EAST)[1] == pytest.approx(0.25)  # 0 degrees: an echo
    # Facing north-east, the right sonar looks east and meets the wall head-on; the
    # front one meets it at 45 degrees, past 30: the ping goes away, no echo.
    left, front, right = w.place((4, 4), NORTH_EAST)
    assert right == pytest.approx(0.25) and math.isinf(front)
    assert world(grid, specular_deg=45.0).place((4, 4), NORTH_EAST)[1] == pytest.approx(
        0.25 * math.sqrt(2))


def test_a_cone_sees_what_the_centre_ray_misses():
    grid = np.zeros((9, 9))
    grid[5, 7] = 1  # 11 degrees left of the front ray from (4, 2)
    assert world(grid, cone_deg=0.0).place((4, 2), EAST)[1] == pytest.approx(0.55)
    wide = world(grid, cone_deg=30.0, cone_rays=5).place((4, 2), EAST)[1]
    assert wide < 0.55  # a ray of the cone hit the obstacle first


def test_quantisation_rounds_to_whole_quanta():
    out = quantise(np.array([0.1234, 0.125, np.inf]), 0.01)
    np.testing.assert_allclose(out[:2], [0.12, 0.12])  # round half to even
    assert math.isinf(out[2])
    assert quantise(0.1234, 0.0) == 0.1234


def pings(obs, cfg, count, seed=0):
    draws = FaultDraws([np.random.default_rng(seed)])
    return np.array([add_faults(obs, cfg, draws.take(np.zeros(1, dtype=int))[0])
                     for _ in range(count)])


def test_noise_loss_and_crosstalk_rates_hold_over_many_pings():
    cfg = WorldConfig(noise_m=0.01, dropout=0.1, crosstalk=0.05, max_range_m=4.0)
    got = pings([1.0, 1.0, 1.0], cfg, 20_000, seed=7)
    lost = np.isinf(got)
    assert lost.mean() == pytest.approx(0.1 * 0.95, abs=0.01)  # a ghost can fill a loss
    # A ghost is uniform between min_range and the truth: (0.95 - 0.02) / (1 - 0.02) of
    # them land 5 noise sigmas below it.
    assert (got < 0.95).mean() == pytest.approx(0.05 * 0.93 / 0.98, abs=0.005)
    near_truth = got[np.abs(got - 1.0) < 0.05]
    assert near_truth.std() == pytest.approx(0.01, rel=0.05)


def test_readings_past_the_sensor_max_are_lost():
    cfg = WorldConfig(max_range_m=2.5, noise_m=0.0, crosstalk=0.0, dropout=1e-12)
    out = pings([2.4, 2.6, np.inf], cfg, 1)[0]
    assert out[0] == 2.4 and np.all(np.isinf(out[1:]))


def test_presets_are_world_configs_and_unknown_names_are_refused():
    for name in SONAR_PRESETS:
        WorldConfig(**preset(name))
    assert WorldConfig(**preset('ideal')) == WorldConfig()  # the paper's world is the default
    with pytest.raises(KeyError, match="sonar preset must be one of \\['hc_sr04', 'ideal'\\]"):
        preset('srf05')


def test_a_ghost_at_contact_stays_within_the_sensor_range():
    cfg = WorldConfig(crosstalk=1.0, min_range_m=0.02)
    out = pings([0.0, 0.0, 0.5], cfg, 1)[0]
    assert out[0] == out[1] == 0.02 and 0.02 <= out[2] <= 0.5


def test_each_fault_from_its_draw():
    cfg = WorldConfig(noise_m=0.02, dropout=0.1, crosstalk=0.05, min_range_m=0.02,
                      max_range_m=4.0)
    draws = np.array([[0.5, 0.0, -1.0],     # noise, in sigmas
                      [0.5, 0.05, 0.5],     # loss below 0.1: the middle echo is lost
                      [0.01, 0.5, 0.5],     # crosstalk below 0.05: the left one is a ghost
                      [0.5, 0.5, 0.5]])     # the ghost lands halfway from min to the truth
    out = add_faults([1.0, 1.0, 1.0], cfg, draws)
    assert out[0] == pytest.approx(0.02 + (1.01 - 0.02) * 0.5, abs=0.005)
    assert math.isinf(out[1]) and out[2] == pytest.approx(0.98)


def test_twin_worlds_draw_alike_block_after_block():
    a, b = FaultDraws([np.random.default_rng(3)]), FaultDraws([np.random.default_rng(3)])
    one = np.zeros(1, dtype=int)
    first = np.array([a.take(one)[0] for _ in range(FaultDraws.BLOCK + 5)])
    assert np.array_equal(first, np.array([b.take(one)[0] for _ in range(len(first))]))
    assert not np.array_equal(first[:5], first[FaultDraws.BLOCK:])  # a new block, new draws


def test_taking_for_some_worlds_moves_only_their_draws():
    batch = FaultDraws([np.random.default_rng(s) for s in (1, 2)])
    single = FaultDraws([np.random.default_rng(2)])
    batch.take(np.array([0]))
    batch.take(np.array([0]))
    assert np.array_equal(batch.take(np.array([1]))[0], single.take(np.zeros(1, dtype=int))[0])
