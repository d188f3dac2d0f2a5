"""Range readings in metres (REP 117) to the fuzzy model's centimetres."""

import math

import numpy as np

from fql_sonar.fuzzy import DOMAIN_CM, memberships

# The sonar's limits as the learner reads them: the HC-SR04's 2 cm minimum, and the
# fuzzy domain's 250 cm (farther is `far` anyway). One home for every module's defaults.
MIN_RANGE_M = 0.02
MAX_RANGE_M = DOMAIN_CM[1] / 100.0


def limits_error(min_range_m, max_range_m):
    """Why the limits cannot bound a reading (None when 0 <= min < max, both finite)."""
    lo, hi = float(min_range_m), float(max_range_m)
    if not math.isfinite(lo):
        return f'min_range is {lo}, not a finite number'
    if not math.isfinite(hi):
        return f'max_range is {hi}, not a finite number'
    if not 0.0 <= lo < hi:
        return f'range limits must satisfy 0 <= min_range < max_range, got {lo} and {hi}'
    return None


def reading_error(range_m, min_range_m, max_range_m):
    """Why one Range message cannot be used (None when it can).

    REP 117 allows +inf (nothing in range), -inf (too close) and NaN (an invalid
    reading, which the learner treats as a stop); a finite negative distance is none
    of these.
    """
    error = limits_error(min_range_m, max_range_m)
    if error:
        return error
    r = float(range_m)
    if math.isfinite(r) and r < 0.0:
        return f'range is {r}: a distance cannot be negative (REP 117: -inf is too close)'
    return None


def to_centimetres(range_m, min_range_m, max_range_m):
    """Centimetres for the fuzzy model, elementwise (limits broadcast against ranges).

    +inf or above max_range -> +inf (nothing in range, so far); -inf or below
    min_range -> 0 (too close, so near); NaN -> NaN (invalid: the caller must
    drop the scan). Raises ValueError for limits that are not 0 <= min < max.
    """
    lo, hi = np.asarray(min_range_m, dtype=float), np.asarray(max_range_m, dtype=float)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo >= 0.0)
            and np.all(lo < hi)):
        raise ValueError(f'range limits must satisfy 0 <= min < max, got min={lo} max={hi}')
    r = np.asarray(range_m, dtype=float)
    cm = np.where(r > hi, np.inf, np.where(r < lo, 0.0, r * 100.0))
    return cm if cm.ndim else float(cm)


def winning_sets(range_m, min_range_m, max_range_m):
    """NEAR, MIDDLE or FAR of each reading: its largest membership (+inf is far)."""
    cm = to_centimetres(np.asarray(range_m, dtype=float), min_range_m, max_range_m)
    return np.argmax(memberships(cm), axis=-1)
