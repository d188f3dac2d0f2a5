import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fql_sonar.fuzzy import (
    STATE_CODES,
    STATE_REWARDS,
    activations,
    fuzzy_reward,
    memberships,
    normalise,
)

EDGE = math.exp(-625 / 1500)  # 25 cm from a centre: 0.6592...
CROSS = math.exp(-62.5**2 / 1500)  # 62.5 cm: near = middle = 0.0740


def scalar_memberships(x):
    """Eq. 5 written out case by case, as in the paper."""
    x = min(max(x, 0.0), 250.0)
    near = math.exp(-(x**2) / 1500) if 0 <= x < 100 else 0.0
    middle = math.exp(-((x - 125) ** 2) / 1500) if 25 < x < 225 else 0.0
    far = math.exp(-((x - 250) ** 2) / 1500) if 150 < x <= 250 else 0.0
    return [near, middle, far]


def test_centres_are_one_for_their_set_only():
    np.testing.assert_allclose(
        memberships([0.0, 125.0, 250.0]),
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        rtol=0, atol=1e-15,
    )


def test_crossing_at_62_5_cm():
    near, middle, far = memberships(62.5)
    assert near == pytest.approx(0.07397, abs=1e-5)
    assert near == pytest.approx(CROSS, rel=1e-12)
    assert middle == pytest.approx(near, rel=1e-12)
    assert far == 0.0


@pytest.mark.parametrize(
    ('d', 'expected'),
    [
        (25.0, [EDGE, 0.0, 0.0]),  # middle opens after 25
        (100.0, [0.0, EDGE, 0.0]),  # near closes before 100
        (150.0, [0.0, EDGE, 0.0]),  # far opens after 150
        (225.0, [0.0, 0.0, EDGE]),  # middle closes before 225
        (99.999, [math.exp(-(99.999**2) / 1500), math.exp(-(25.001**2) / 1500), 0.0]),
    ],
)
def test_interval_edges(d, expected):
    np.testing.assert_allclose(memberships(d), expected, rtol=1e-12, atol=0)


@pytest.mark.parametrize(
    ('d', 'same_as'),
    [(-5.0, 0.0), (-np.inf, 0.0), (300.0, 250.0), (np.inf, 250.0)],
)
def test_clamping(d, same_as):
    np.testing.assert_array_equal(memberships(d), memberships(same_as))


def test_nan_propagates():
    assert np.all(np.isnan(memberships(np.nan)))
    assert np.all(np.isnan(activations([10.0, np.nan, 200.0])))
    assert np.isnan(fuzzy_reward([10.0, np.nan, 200.0]))


def test_shapes():
    assert memberships(np.zeros((4, 5))).shape == (4, 5, 3)
    assert activations(np.zeros((4, 5, 3))).shape == (4, 5, 27)
    assert fuzzy_reward(np.zeros((4, 5, 3))).shape == (4, 5)


def test_state_codes_in_index_order():
    assert len(STATE_CODES) == 27
    assert STATE_CODES[0] == '000'
    assert STATE_CODES[5] == '012'
    assert STATE_CODES[9 * 2 + 3 * 1 + 0] == '210'
    assert STATE_CODES[26] == '222'


def test_state_rewards_eq_6_7():
    assert STATE_REWARDS.shape == (27,)
    assert STATE_REWARDS[STATE_CODES.index('222')] == 20.0
    assert STATE_REWARDS[STATE_CODES.index('121')] == pytest.approx(12.1306, abs=1e-4)
    assert STATE_REWARDS[STATE_CODES.index('202')] == pytest.approx(2.7067, abs=1e-4)
    assert sorted(set(np.round(STATE_REWARDS, 2))) == [2.71, 12.13, 20.0]


def test_activation_at_centres_picks_one_state():
    act = activations([0.0, 125.0, 250.0])
    expected = np.zeros(27)
    expected[STATE_CODES.index('012')] = 1.0
    np.testing.assert_allclose(act, expected, rtol=0, atol=1e-15)


def test_activation_is_product_of_memberships():
    left, front, right = 62.5, 25.0, 200.0
    act = activations([left, front, right])
    mu = [scalar_memberships(x) for x in (left, front, right)]
    i = STATE_CODES.index('102')
    assert act[i] == pytest.approx(mu[0][1] * mu[1][0] * mu[2][2], rel=1e-12)
    assert act[i] == pytest.approx(CROSS * EDGE * math.exp(-(50**2) / 1500), rel=1e-12)


def test_fuzzy_reward_hand_computed():
    # left at 62.5 is half near, half middle; front and right are far.
    assert fuzzy_reward([62.5, 250.0, 250.0]) == pytest.approx(
        (2.7067 + 12.1306) / 2, abs=1e-4
    )
    assert fuzzy_reward([250.0, 250.0, 250.0]) == 20.0


def test_normalise_sums_to_one_and_refuses_zero():
    act = activations(np.array([[62.5, 10.0, 240.0], [125.0, 125.0, 125.0]]))
    np.testing.assert_allclose(normalise(act).sum(axis=-1), [1.0, 1.0], rtol=1e-12)
    with pytest.raises(ValueError, match='zero or NaN total'):
        normalise(np.zeros(27))
    with pytest.raises(ValueError, match='zero or NaN total'):
        normalise(activations([np.nan, 1.0, 1.0]))


distance = st.floats(min_value=0.0, max_value=250.0, allow_nan=False)


@given(st.lists(distance, min_size=3, max_size=3))
def test_activations_never_all_vanish(d):
    assert activations(d).sum() > 0.0


@given(st.floats(min_value=-1e6, max_value=1e6, allow_nan=False))
def test_vectorised_matches_scalar(x):
    np.testing.assert_allclose(memberships(x), scalar_memberships(x), rtol=1e-12, atol=0)
