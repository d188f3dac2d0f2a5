"""How much of a room a run covered: the share of the free area reachable from its start
that the robot's centre visited, on the map's cells.

Reachable means that the robot can stand there with its footprint clear (a disc of its
reach: fql_sim.body.Footprint.reach_m, or the grid world's body_radius_m) and get there
from the start through such cells. That is a little strict for the CR-6, which fits
some gaps at one heading only; a visited cell outside it does not count.
"""

import math

import numpy as np

from fql_sim.rooms import regions


def standing(grids, cell_m, radius_m):
    """(N, H, W) bool: the free cells whose centre is at least radius_m from every
    obstacle cell (the nearest point of its square), for grids (N, H, W) of 0/1."""
    blocked = np.asarray(grids, dtype=bool)
    n, h, w = blocked.shape
    reach = math.ceil(radius_m / cell_m + 0.5)
    near = blocked.copy()
    for di in range(-reach, reach + 1):
        for dj in range(-reach, reach + 1):
            gap = cell_m * math.hypot(max(abs(di) - 0.5, 0.0), max(abs(dj) - 0.5, 0.0))
            if (di or dj) and gap < radius_m:
                near |= _shifted(blocked, di, dj)
    return ~near


def _shifted(a, di, dj):
    """a moved by (di, dj) cells along its last two axes; what comes in is blocked."""
    out = np.ones_like(a)
    h, w = a.shape[-2:]
    out[..., max(di, 0):h + min(di, 0), max(dj, 0):w + min(dj, 0)] = \
        a[..., max(-di, 0):h + min(-di, 0), max(-dj, 0):w + min(-dj, 0)]
    return out


def reachable(grids, starts, cell_m, radius_m):
    """(N, H, W) bool: the standing cells 4-connected to each start (N, 2) row, col; the
    start counts though the disc may not fit there (a footprint at its heading did)."""
    ok = standing(grids, cell_m, radius_m)
    starts = np.asarray(starts, dtype=int)
    seen = np.zeros_like(ok)
    for n, (i, j) in enumerate(starts):
        ok[n, i, j] = True
        labels = regions(~ok[n])
        seen[n] = labels == labels[i, j]
    return seen


def coverage(visited, reach):
    """(N,) the share of each reachable area (N, H, W) that visited (N, H, W) holds."""
    return (visited & reach).sum(axis=(1, 2)) / np.maximum(reach.sum(axis=(1, 2)), 1)
