"""Sonar ranges in metres to the agent's normalised rule activations."""

import numpy as np

from fql_sim.batched import grown
from fql_sonar import fuzzy, fuzzy_kernels
from fql_sonar.fuzzy import ACTIVE_THRESHOLD
from fql_sonar.fuzzy_kernels import fuzzy_memberships
from fql_sonar.ranges import MAX_RANGE_M, MIN_RANGE_M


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
    """`phi` of memberships mu (N, 3, 3) from `fuzzy_kernels.fuzzy_memberships`: (N, 27)."""
    out = np.empty((len(mu), fuzzy.N_STATES))
    if not fuzzy_kernels.activations(mu, threshold, out):
        raise ValueError('activations have a zero or NaN total: invalid scan')
    return out


def distinct_phi(obs_m, min_range_m, max_range_m, threshold=ACTIVE_THRESHOLD):
    """`phi` of scans obs_m (N, 3) that repeat, as a noise-free world's poses do, each
    distinct scan's taken once: (table (S, 27), index (N,)), table[index] having the bits
    of phi(obs_m). A table of every pose's phi would be most of a learning run's memory
    (44 MB for 16 maps, where the distinct scans take 5.5 MB), and its first touch, on
    this machine, a third of a second."""
    readings, which = fuzzy_kernels.distinct(obs_m)
    if len(readings) >= 2**21:  # a scan's key, three reading numbers, must fit in 63 bits
        raise ValueError(f'{len(readings)} distinct readings: too many to key by scan')
    mu, valid = fuzzy_kernels.reading_memberships(readings[None], min_range_m, max_range_m)
    if not valid:
        raise ValueError('invalid scan (NaN reading) among the poses')
    which = which.reshape(-1, 3)
    firsts, index = fuzzy_kernels.distinct_keys((which[:, 0] * len(readings) + which[:, 1])
                                          * len(readings) + which[:, 2])
    return phi_of(mu[0][which[firsts]], threshold), index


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


class PosePhi:
    """`phi` of a noise-free batched grid world's poses, by their table rows, each pose's
    taken once: an episode comes back to the poses it turned through."""

    def __init__(self, world, threshold=ACTIVE_THRESHOLD):
        self.world, self.threshold = world, threshold
        self.table = np.empty((0, fuzzy.N_STATES))
        self.known = np.zeros(0, dtype=bool)
        self.filled = 0  # rows below this are known

    def __call__(self, rows):
        """rows (N,) of world.rows: (N, 27), the bits of phi(world.sonar[rows])."""
        return self._table_for(rows)[rows]

    def built(self):
        """The table, holding the phi of every pose whose cell's tables the world has built
        (a new array when it grows)."""
        end = self.world.used * self.world.k
        table = self._table_for(np.arange(self.filled, end))
        self.filled = end
        return table

    def _table_for(self, rows):
        size = len(self.world.rewards)  # the world's tables grow as robots reach new cells
        if size > len(self.known):
            old = len(self.known)
            self.table, self.known = grown(self.table, size), grown(self.known, size)
            self.known[old:] = False
        new = rows[~self.known[rows]]
        if len(new):
            new = np.unique(new)
            cfg = self.world.config
            self.table[new] = phi(self.world.sonar[new], cfg.min_range_m, cfg.max_range_m,
                                  self.threshold)
            self.known[new] = True
        return self.table
