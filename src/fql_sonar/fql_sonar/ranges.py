"""Range readings in metres (REP 117) to the fuzzy model's centimetres."""

import functools
import math

import numpy as np

from fql_sonar import fuzzy, kernels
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


def fuzzy_memberships(obs_m, min_range_m=MIN_RANGE_M, max_range_m=MAX_RANGE_M):
    """Eq. 5 of readings in metres, compiled: (N, 3, 3) memberships of the rows of obs_m
    (..., 3), with `fuzzy.memberships(to_centimetres(...))`'s bits (NaN rows stay NaN), and
    whether every reading is a number. Limits: one value, per sensor (3,), or per row."""
    rows = np.ascontiguousarray(np.asarray(obs_m, dtype=float).reshape(-1, 3))
    lo, hi = _limit_rows(min_range_m, max_range_m)
    exponents = np.empty((len(rows), 3, 3))
    valid = kernels.membership_exponents(rows, lo, hi, fuzzy.LOWER_CM, fuzzy.UPPER_CM,
                                         fuzzy.LOWER_CLOSED, fuzzy.UPPER_CLOSED,
                                         fuzzy.CENTRES_CM, fuzzy.SPREAD, exponents)
    return np.exp(exponents), valid


def _limit_rows(min_range_m, max_range_m):
    """The range limits as (1, 3) or (N, 3) arrays; ValueError unless 0 <= min < max."""
    lo, hi = _plain(min_range_m), _plain(max_range_m)
    if lo is not None and hi is not None:  # the learner's lists, the worlds' floats: 1 us
        return _sensor_limits(lo, hi)
    if np.ndim(min_range_m) <= 1 and np.ndim(max_range_m) <= 1:  # one value, or per sensor
        return _sensor_limits(tuple(np.ravel(min_range_m).tolist()),
                              tuple(np.ravel(max_range_m).tolist()))
    lo, hi = (np.ascontiguousarray(np.broadcast_to(x, np.broadcast_shapes(np.shape(x), (3,)))
                                   .reshape(-1, 3), dtype=float)
              for x in (min_range_m, max_range_m))
    _check(lo, hi)
    return lo, hi


def _plain(limit):
    """A float, or a list or tuple of floats, as the cache's key; None for anything else."""
    if isinstance(limit, float | int):
        return (float(limit),)
    if isinstance(limit, list | tuple) and all(isinstance(x, float | int) for x in limit):
        return tuple(float(x) for x in limit)
    return None


@functools.lru_cache(maxsize=64)  # a run sees one or two sets of limits: build them once
def _sensor_limits(min_range_m, max_range_m):
    lo, hi = (np.ascontiguousarray(np.broadcast_to(np.array(x, dtype=float), (1, 3)))
              for x in (min_range_m, max_range_m))
    _check(lo, hi)
    lo.flags.writeable = hi.flags.writeable = False
    return lo, hi


def _check(lo, hi):
    for pair in zip(lo.ravel(), hi.ravel(), strict=True):
        error = limits_error(*pair)
        if error:
            raise ValueError(error)
