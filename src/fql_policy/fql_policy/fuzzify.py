"""Sonar ranges in metres to the agent's normalised rule activations."""

import functools

import numpy as np

from fql_policy import kernels
from fql_sonar import fuzzy
from fql_sonar.fuzzy import ACTIVE_THRESHOLD
from fql_sonar.ranges import MAX_RANGE_M, MIN_RANGE_M, limits_error


def phi(obs_m, min_range_m=MIN_RANGE_M, max_range_m=MAX_RANGE_M, threshold=ACTIVE_THRESHOLD):
    """Normalised activations of the active states, the rest zeroed.

    The dominant state always stays active, so any threshold in [0, 1) leaves a
    state to act on. obs_m (..., 3) -> (..., 27), the bits of `fuzzy.activations`
    normalised. Raises ValueError for an invalid scan (NaN).
    """
    obs = np.asarray(obs_m, dtype=float)
    rows = np.ascontiguousarray(obs.reshape(-1, 3))
    lo, hi = _limits(min_range_m, max_range_m)
    exponents = np.empty((len(rows), 3, 3))
    if not kernels.membership_exponents(rows, lo, hi, fuzzy.LOWER_CM, fuzzy.UPPER_CM,
                                        fuzzy.LOWER_CLOSED, fuzzy.UPPER_CLOSED,
                                        fuzzy.CENTRES_CM, fuzzy.SPREAD, exponents):
        raise ValueError(f'invalid scan (NaN reading): {obs_m}')
    out = np.empty((len(rows), fuzzy.N_STATES))
    if not kernels.activations(np.exp(exponents), threshold, out):
        raise ValueError('activations have a zero or NaN total: invalid scan')
    return out.reshape(obs.shape[:-1] + (fuzzy.N_STATES,))


def _limits(min_range_m, max_range_m):
    """The range limits as (1, 3) or (N, 3) arrays; ValueError unless 0 <= min < max."""
    if np.ndim(min_range_m) <= 1 and np.ndim(max_range_m) <= 1:  # one value, or per sensor
        return _sensor_limits(tuple(np.ravel(min_range_m).tolist()),
                              tuple(np.ravel(max_range_m).tolist()))
    lo, hi = (np.ascontiguousarray(np.broadcast_to(x, np.broadcast_shapes(np.shape(x), (3,)))
                                   .reshape(-1, 3), dtype=float)
              for x in (min_range_m, max_range_m))
    for pair in zip(lo.ravel(), hi.ravel(), strict=True):
        _check(*pair)
    return lo, hi


@functools.lru_cache(maxsize=64)  # a run sees one or two sets of limits: build them once
def _sensor_limits(min_range_m, max_range_m):
    lo, hi = (np.ascontiguousarray(np.broadcast_to(np.array(x, dtype=float), (1, 3)))
              for x in (min_range_m, max_range_m))
    for pair in zip(lo[0], hi[0], strict=True):
        _check(*pair)
    lo.flags.writeable = hi.flags.writeable = False
    return lo, hi


def _check(min_range_m, max_range_m):
    error = limits_error(min_range_m, max_range_m)
    if error:
        raise ValueError(error)


class Fuzzifier:
    """`phi` of one scan, cached: a noise-free world yields a few thousand distinct scans."""

    def __init__(self, min_range_m=MIN_RANGE_M, max_range_m=MAX_RANGE_M,
                 threshold=ACTIVE_THRESHOLD, max_entries=200_000):
        self.args = (min_range_m, max_range_m, threshold)
        self.cache = {}
        self.max_entries = max_entries

    def __call__(self, obs_m):
        key = tuple(obs_m)
        out = self.cache.get(key)
        if out is None:
            if len(self.cache) >= self.max_entries:
                self.cache.clear()
            out = self.cache[key] = phi(obs_m, *self.args)
            out.flags.writeable = False
        return out
