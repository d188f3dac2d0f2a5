import math

import numpy as np
import pytest

from fql_sonar import Action
from fql_sonar.ranges import to_centimetres


@pytest.mark.parametrize(
    ('metres', 'cm'),
    [
        (1.25, 125.0),
        (0.02, 2.0),  # min_range itself is a reading
        (2.5, 250.0),
        (0.01, 0.0),  # below min: too close
        (-math.inf, 0.0),
        (2.6, math.inf),  # above max: nothing in range
        (math.inf, math.inf),
    ],
)
def test_rep117(metres, cm):
    assert to_centimetres(metres, 0.02, 2.5) == cm


def test_nan_is_invalid_not_a_distance():
    assert math.isnan(to_centimetres(math.nan, 0.02, 2.5))


def test_vectorised():
    out = to_centimetres(np.array([0.5, np.inf, -np.inf, np.nan]), 0.02, 2.5)
    np.testing.assert_array_equal(out[:3], [50.0, np.inf, 0.0])
    assert np.isnan(out[3])


@pytest.mark.parametrize(('lo', 'hi'), [(2.5, 0.02), (-1.0, 2.0), (0.0, math.nan), (0.0, math.inf)])
def test_bad_limits_are_refused(lo, hi):
    with pytest.raises(ValueError, match='range limits'):
        to_centimetres(1.0, lo, hi)


def test_action_vocabulary():
    assert [a.name for a in Action] == ['FORWARD', 'TURN_LEFT', 'TURN_RIGHT']
    assert [int(a) for a in Action] == [0, 1, 2]
