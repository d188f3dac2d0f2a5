import math

import numpy as np
import pytest

from fql_sonar.reward import RewardConfig, sonar_reward, step_reward


def test_sonar_reward_of_a_scan_in_metres():
    assert sonar_reward([2.5, math.inf, 3.0], 0.02, 2.5) == 20.0  # all far
    assert sonar_reward([2.5, -math.inf, 2.5], 0.02, 2.5) == pytest.approx(20 * math.exp(-2))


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
                                 dict(collision_penalty=-math.inf)])
def test_bad_reward_config_is_refused(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        RewardConfig(**bad)
