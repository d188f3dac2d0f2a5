import math

import numpy as np
import pytest

from fql_sonar import Action
from fql_sonar.fuzzy import FAR, MIDDLE, NEAR
from fql_sonar.ranges import to_centimetres, winning_sets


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


@pytest.mark.parametrize(('r', 'lo', 'hi', 'error'), [
    (1.0, 0.02, 2.5, None),
    (math.inf, 0.02, 2.5, None),
    (-math.inf, 0.02, 2.5, None),
    (math.nan, 0.02, 2.5, None),  # REP 117: invalid, the learner's to stop on
    (-0.5, 0.02, 2.5, 'range is -0.5: a distance cannot be negative (REP 117: -inf is too close)'),
    (1.0, math.nan, 2.5, 'min_range is nan, not a finite number'),
    (1.0, 0.02, math.inf, 'max_range is inf, not a finite number'),
    (1.0, 3.0, 1.0, 'range limits must satisfy 0 <= min_range < max_range, got 3.0 and 1.0'),
    (1.0, -0.1, 1.0, 'range limits must satisfy 0 <= min_range < max_range, got -0.1 and 1.0'),
])
def test_reading_error_names_the_field(r, lo, hi, error):
    from fql_sonar.ranges import reading_error

    assert reading_error(r, lo, hi) == error


def test_limits_broadcast_per_sensor():
    cm = to_centimetres(np.array([0.5, 0.5, 0.5]), [0.02, 0.6, 0.02], [2.5, 2.5, 0.4])
    assert cm.tolist() == [50.0, 0.0, math.inf]


def test_winning_sets_of_readings():
    got = winning_sets([0.3, 0.6, 0.7, 1.2, 2.0, math.inf, -math.inf], 0.02, 2.5)
    # 60 cm: near 0.603 of the mass, 70 cm: middle (memberships 0.038 and 0.133).
    assert got.tolist() == [NEAR, NEAR, MIDDLE, MIDDLE, FAR, FAR, NEAR]


def test_reading_ranges_does_not_load_numba():
    # The driver reads ranges and builds Range messages on the robot: numba's start-up
    # (about half a second and 60 MB) belongs to the modules that fuzzify.
    import subprocess
    import sys

    code = ('import sys, fql_sonar.ranges, fql_sonar.actions; '
            'sys.exit("numba" in sys.modules)')
    assert subprocess.run([sys.executable, '-c', code]).returncode == 0
