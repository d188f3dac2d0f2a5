import math

import numpy as np
import pytest

from fql_sonar.fuzzy import fuzzy_reward
from fql_sonar.fuzzy_kernels import distinct, sum_row
from fql_sonar.ranges import to_centimetres
from fql_sonar.reward import (
    NewGround,
    RewardConfig,
    cell_of,
    cone_rewards,
    sonar_reward,
    step_reward,
)


def scans(n, seed=0):
    """Readings in metres, past both limits too, with a few REP 117 infinities."""
    rng = np.random.default_rng(seed)
    infinities = rng.choice([np.inf, -np.inf], size=(n, 3))
    return np.where(rng.random((n, 3)) < 0.07, infinities, rng.uniform(-0.1, 3.0, (n, 3)))


def test_sonar_reward_of_a_scan_in_metres():
    assert sonar_reward([2.5, math.inf, 3.0], 0.02, 2.5) == 20.0  # all far
    assert sonar_reward([2.5, -math.inf, 2.5], 0.02, 2.5) == pytest.approx(20 * math.exp(-2))


def test_compiled_reward_has_the_numpy_models_bits():
    x = scans(50_000)
    assert np.array_equal(sonar_reward(x, 0.02, 2.5), fuzzy_reward(to_centimetres(x, 0.02, 2.5)))
    # Every half centimetre, and the set edges (25, 100, 150, 225 cm) where memberships jump.
    cm = np.arange(0.0, 2.6, 0.005)
    grid = np.stack(np.meshgrid(cm, cm[::7], cm[::11]), axis=-1).reshape(4, -1, 3)
    reference = fuzzy_reward(to_centimetres(grid, 0.02, 4.0))
    assert np.array_equal(sonar_reward(grid, 0.02, 4.0), reference)
    one = sonar_reward(x[5], 0.02, 2.5)
    assert np.ndim(one) == 0 and one == fuzzy_reward(to_centimetres(x[5], 0.02, 2.5))


def test_distinct_keeps_the_bits_and_numbers_values_as_first_seen():
    values = np.array([0.5, -0.0, 0.5, np.nan, 0.0, np.inf, -0.0, np.nan, 0.5])
    seen, index = distinct(values)
    assert index.tolist() == [0, 1, 0, 2, 3, 4, 1, 2, 0]
    assert np.array_equal(seen.view(np.int64), values[[0, 1, 3, 4, 5]].view(np.int64))
    many = np.random.default_rng(1).integers(0, 5000, 40_000) * 0.01  # collisions, a full table
    seen, index = distinct(many)
    assert np.array_equal(seen[index], many) and len(seen) == len(np.unique(many))


def test_cone_rewards_are_the_rewards_of_the_gathered_scans():
    readings = scans(500, seed=3).reshape(-1, 6)  # 6 readings a row, scans of 3 of them
    cone_of = np.array([[0, 1, 2], [3, 4, 5], [5, 0, 0], [2, 2, 2]])
    out = cone_rewards(readings, cone_of, 0.02, 2.5)
    expected = sonar_reward(readings[:, cone_of], 0.02, 2.5)
    assert np.array_equal(out, expected)


def test_nan_reading_gives_a_nan_reward_and_bad_limits_an_error():
    x = scans(10, seed=2)
    x[4, 2] = np.nan
    got = sonar_reward(x, 0.02, 2.5)
    assert np.isnan(got[4]) and np.isfinite(np.delete(got, 4)).all()
    with pytest.raises(ValueError, match='range limits'):
        sonar_reward(x, 0.5, 0.5)


@pytest.mark.parametrize('n', [8, 9, 15, 16, 27, 64, 81, 128])
def test_kernel_sum_has_numpys_bits(n):
    # The kernels replaced numpy reductions: their sums must round the same way.
    rows = np.random.default_rng(n).random((2000, n)) * 1e3
    assert [sum_row(r) for r in rows] == rows.sum(axis=1).tolist()



@pytest.mark.parametrize(('collided', 'turned', 'fuzzy', 'expected'), [
    (False, False, True, 12.5),
    (False, True, True, 10.5),  # 12.5 less the turn cost
    (True, False, True, -100.0),
    (False, True, False, -2.0),  # no fuzzy reward: only the turn cost
    (False, False, False, 0.0),
])
def test_step_reward_rules(collided, turned, fuzzy, expected):
    config = RewardConfig(fuzzy=fuzzy, collision_penalty=-100.0, turn_cost=2.0)
    assert step_reward(12.5, collided, turned, config) == expected


def test_step_reward_is_elementwise():
    got = step_reward(np.array([20.0, 20.0, 3.0]), np.array([False, True, False]),
                      np.array([True, False, False]), RewardConfig(turn_cost=2.0))
    np.testing.assert_array_equal(got, [18.0, -100.0, 3.0])


@pytest.mark.parametrize('bad', [dict(turn_cost=-1.0), dict(turn_cost=math.nan),
                                 dict(collision_penalty=-math.inf),
                                 dict(collision_penalty=1.0)])
def test_bad_reward_config_is_refused(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        RewardConfig(**bad)


def test_new_ground_is_a_stride_onto_a_cell_the_episode_has_not_stood_on():
    ground = NewGround(2)
    ground.reset([0, 1], [(5, 5), None])
    # robot 0: a stride to a new cell, a turn there, a stride back to the start;
    # robot 1 (start unknown): a stride, then no cell at all
    assert list(ground.entered([(5, 6), (1, 1)], [True, True])) == [True, True]
    assert list(ground.entered([(5, 6), None], [False, True])) == [False, False]
    assert list(ground.entered([(5, 5), (1, 1)], [True, True])) == [False, False]
    ground.reset([0], [(5, 6)])
    assert list(ground.entered([(5, 5), (1, 2)], [True, False])) == [True, False]
    assert list(ground.entered([(5, 5), (1, 2)], [True, True])) == [False, False]


def test_cell_of_a_pose_floors_its_metres_and_has_none_without_one():
    assert cell_of(0.25, 1.01) == (10, 2)
    assert cell_of(-0.01, 0.0) == (0, -1)
    assert cell_of(math.nan, 0.0) is None


def test_a_negative_new_cell_reward_is_refused():
    with pytest.raises(ValueError, match=r'new_cell_reward must be in \[0.0, 1000.0\], got -1.0'):
        RewardConfig(new_cell_reward=-1.0)
