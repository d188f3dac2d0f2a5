"""Sonar ranges in metres to the agent's normalised rule activations."""

import numpy as np

from fql_sonar.fuzzy import activations, normalise
from fql_sonar.ranges import to_centimetres


def phi(obs_m, min_range_m=0.02, max_range_m=2.5, threshold=1e-3):
    """Normalised activations of the active states, the rest zeroed.

    The dominant state always stays active, so any threshold in [0, 1) leaves a
    state to act on. obs_m (..., 3) -> (..., 27). Raises ValueError for an invalid
    scan (NaN).
    """
    cm = to_centimetres(obs_m, min_range_m, max_range_m)
    if np.isnan(cm).any():
        raise ValueError(f'invalid scan (NaN reading): {obs_m}')
    act = normalise(activations(cm))
    act[(act < threshold) & (act < act.max(axis=-1, keepdims=True))] = 0.0
    return normalise(act)


class Fuzzifier:
    """`phi` of one scan, cached: a noise-free world yields a few thousand distinct scans."""

    def __init__(self, min_range_m=0.02, max_range_m=2.5, threshold=1e-3, max_entries=200_000):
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
