"""Eqs. 5-7 of `fql_sonar.fuzzy` for readings in metres, compiled, with its bits.

numpy keeps eq. 5's exponential: numba's exp differs from it in the last bit for about
1 argument in 20. Sums over the 27 states add in numpy's pairwise order. A module of its
own: what only reads ranges (the driver) does not load numba.
"""

import functools

import numba
import numpy as np

from fql_sonar import fuzzy
from fql_sonar.ranges import MAX_RANGE_M, MIN_RANGE_M, limits_error

_jit = numba.njit(cache=True, nogil=True)
# Helpers that take arrays: a call counts references to each, dearer than their work.
_inline = numba.njit(cache=True, nogil=True, inline='always')


@_jit
def sum_row(x):
    """x.sum() for a contiguous row of 8 to 128 values, in numpy's pairwise order: eight
    running sums, combined as a tree, then the tail. Scalars, not an array: no allocation."""
    n = x.shape[0]
    r0, r1, r2, r3, r4, r5, r6, r7 = x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]
    i = 8
    while i < n - n % 8:
        r0 += x[i]
        r1 += x[i + 1]
        r2 += x[i + 2]
        r3 += x[i + 3]
        r4 += x[i + 4]
        r5 += x[i + 5]
        r6 += x[i + 6]
        r7 += x[i + 7]
        i += 8
    total = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        total += x[i]
        i += 1
    return total


@_jit
def membership_exponents(ranges_m, min_m, max_m, lower, upper, lower_closed, upper_closed,
                         centres, spread, out):
    """out[n, k, j]: the exponent of reading k's membership in set j, -inf outside the
    set's interval (exp gives 0), NaN for a NaN reading. ranges_m (N, W) in metres as
    `ranges.to_centimetres` reads them; limits (1, W) or (N, W). False if a reading is NaN."""
    lo, hi = lower[0], upper[upper.shape[0] - 1]
    valid = True
    for n in range(ranges_m.shape[0]):
        row = n if min_m.shape[0] > 1 else 0
        for k in range(ranges_m.shape[1]):
            r = ranges_m[n, k]
            if np.isnan(r):
                out[n, k, :] = np.nan
                valid = False
                continue
            cm = np.inf if r > max_m[row, k] else (0.0 if r < min_m[row, k] else r * 100.0)
            d = min(max(cm, lo), hi)
            for j in range(3):
                above = d >= lower[j] if lower_closed[j] else d > lower[j]
                below = d <= upper[j] if upper_closed[j] else d < upper[j]
                x = d - centres[j]
                out[n, k, j] = -(x * x) / spread if above and below else -np.inf
    return valid


@_jit
def _products(mu, act):
    """The 27 product activations of (left, front, right) memberships mu (3, 3)."""
    for a in range(3):
        for b in range(3):
            for c in range(3):
                act[9 * a + 3 * b + c] = mu[0, a] * mu[1, b] * mu[2, c]


@_jit
def _normalise(act):
    total = sum_row(act)
    if not total > 0.0:
        return False
    for s in range(act.shape[0]):
        act[s] /= total
    return True


@_jit
def activations(mu, threshold, out):
    """Normalised product activations of memberships mu (N, 3, 3), those below threshold
    zeroed (never the largest) and renormalised. False where a scan activates nothing."""
    for n in range(mu.shape[0]):
        act = out[n]
        _products(mu[n], act)
        if not _normalise(act):
            return False
        top = act.max()
        for s in range(act.shape[0]):
            if act[s] < threshold and act[s] < top:
                act[s] = 0.0
        _normalise(act)
    return True


@_jit
def rewards(mu, state_rewards, out):
    """Eq. 6's activation-weighted mean of state_rewards (27,) for memberships mu (N, 3, 3);
    NaN memberships give NaN. False where a scan activates nothing."""
    act, weighted = np.empty(27), np.empty(27)
    for n in range(mu.shape[0]):
        _products(mu[n], act)
        out[n] = _weighted_mean(act, state_rewards, weighted)
        if np.isinf(out[n]):
            return False
    return True


@_jit
def cone_rewards(mu, index, cone_of, state_rewards, out):
    """`rewards` of scans whose readings are gathered: out[n, k] is the reward of the
    scan of readings (cone_of[k, 0], cone_of[k, 1], cone_of[k, 2]) of row n, reading d
    of row n having memberships mu[index[n, d]] (mu (U, 3)). False where a scan
    activates nothing."""
    act, weighted = np.empty(27), np.empty(27)
    for n in range(index.shape[0]):
        for k in range(cone_of.shape[0]):
            left, front = index[n, cone_of[k, 0]], index[n, cone_of[k, 1]]
            right = index[n, cone_of[k, 2]]
            for a in range(3):  # _products, on scalars: slices of mu cost more
                for b in range(3):
                    for c in range(3):
                        act[9 * a + 3 * b + c] = mu[left, a] * mu[front, b] * mu[right, c]
            out[n, k] = _weighted_mean(act, state_rewards, weighted)
            if np.isinf(out[n, k]):
                return False
    return True


@_jit
def _distinct(keys, table, index, firsts):
    """index[n]: which distinct key keys[n] is, numbered as first seen; firsts: where
    each first stands. table (a power of 2 above twice the keys, all -1): open
    addressing. Returns how many keys are distinct."""
    mask = np.uint64(table.shape[0] - 1)
    count = 0
    for n in range(keys.shape[0]):
        slot = (np.uint64(keys[n]) * np.uint64(0x9E3779B97F4A7C15)) >> np.uint64(32) & mask
        while table[slot] >= 0 and keys[firsts[table[slot]]] != keys[n]:
            slot = (slot + np.uint64(1)) & mask
        if table[slot] < 0:
            table[slot], firsts[count] = count, n
            count += 1
        index[n] = table[slot]
    return count


def distinct(values):
    """(the distinct values of `values`, each value's index among them): a value is
    its bits, so -0.0 is not 0.0 and a NaN is itself. A hash table, not np.unique's
    sort, which took as long as the memberships it was to save."""
    values = np.ascontiguousarray(values, dtype=float).ravel()
    firsts, index = distinct_keys(values.view(np.int64))
    return values[firsts], index


def distinct_keys(keys):
    """(where each distinct int64 key first stands, each key's index among them)."""
    table = np.full(1 << (2 * len(keys)).bit_length(), -1, dtype=np.int64)
    index, firsts = np.empty(len(keys), dtype=np.int64), np.empty(len(keys), dtype=np.int64)
    count = _distinct(keys, table, index, firsts)
    return firsts[:count], index


@_inline
def _weighted_mean(act, state_rewards, weighted):
    """Eq. 6 of activations act (27,); inf when they sum to 0."""
    for s in range(27):
        weighted[s] = act[s] * state_rewards[s]
    total = sum_row(act)
    if total == 0.0:
        return np.inf
    return sum_row(weighted) / total


def fuzzy_memberships(obs_m, min_range_m=MIN_RANGE_M, max_range_m=MAX_RANGE_M):
    """Eq. 5 of readings in metres, compiled: (N, 3, 3) memberships of the rows of obs_m
    (..., 3), with `fuzzy.memberships(to_centimetres(...))`'s bits (NaN rows stay NaN), and
    whether every reading is a number. Limits: one value, per sensor (3,), or per row."""
    rows = np.ascontiguousarray(np.asarray(obs_m, dtype=float).reshape(-1, 3))
    return _memberships(rows, *_limit_rows(min_range_m, max_range_m))


def reading_memberships(readings_m, min_range_m, max_range_m):
    """Eq. 5 of readings (N, W) that share one pair of limits: (N, W, 3), and whether
    every reading is a number."""
    rows = np.ascontiguousarray(readings_m, dtype=float)
    lo, hi = (np.full((1, rows.shape[1]), float(x)) for x in (min_range_m, max_range_m))
    _check(lo[:, :1], hi[:, :1])
    return _memberships(rows, lo, hi)


def _memberships(rows, lo, hi):
    exponents = np.empty(rows.shape + (3,))
    valid = membership_exponents(rows, lo, hi, fuzzy.LOWER_CM, fuzzy.UPPER_CM,
                                 fuzzy.LOWER_CLOSED, fuzzy.UPPER_CLOSED, fuzzy.CENTRES_CM,
                                 fuzzy.SPREAD, exponents)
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
