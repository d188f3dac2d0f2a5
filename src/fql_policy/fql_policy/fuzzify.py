"""Sonar ranges in metres to the agent's normalised rule activations."""

import numpy as np

from fql_sonar import fuzzy, kernels
from fql_sonar.fuzzy import ACTIVE_THRESHOLD
from fql_sonar.ranges import MAX_RANGE_M, MIN_RANGE_M, fuzzy_memberships


def phi(obs_m, min_range_m=MIN_RANGE_M, max_range_m=MAX_RANGE_M, threshold=ACTIVE_THRESHOLD):
    """Normalised activations of the active states, the rest zeroed.

    The dominant state always stays active, so any threshold in [0, 1) leaves a
    state to act on. obs_m (..., 3) -> (..., 27), the bits of `fuzzy.activations`
    normalised. Raises ValueError for an invalid scan (NaN).
    """
    mu, valid = fuzzy_memberships(obs_m, min_range_m, max_range_m)
    if not valid:
        raise ValueError(f'invalid scan (NaN reading): {obs_m}')
    return phi_of(mu, threshold).reshape(np.shape(obs_m)[:-1] + (fuzzy.N_STATES,))


def phi_of(mu, threshold=ACTIVE_THRESHOLD):
    """`phi` of memberships mu (N, 3, 3) from `ranges.fuzzy_memberships`: (N, 27)."""
    out = np.empty((len(mu), fuzzy.N_STATES))
    if not kernels.activations(mu, threshold, out):
        raise ValueError('activations have a zero or NaN total: invalid scan')
    return out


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
