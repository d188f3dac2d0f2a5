"""Exact distances from cell centres to the first obstacle along a ray.

A vectorised grid traversal (Amanatides and Woo): the distance is where the ray
enters the first occupied cell. A ray through the corner shared by two cells
touches both, so a corner counts as contact.
"""

import numpy as np


def ray_table(grid, angles, max_cells):
    """Distances in cells, shape (len(angles),) + grid.shape; inf past max_cells.

    Occupied origin cells get 0.
    """
    h, w = grid.shape
    ii, jj = np.mgrid[0:h, 0:w]
    n = ii.size
    out = np.empty((len(angles), h, w))
    for k, angle in enumerate(angles):
        dx, dy = np.cos(angle), np.sin(angle)
        dx = 0.0 if abs(dx) < 1e-12 else dx
        dy = 0.0 if abs(dy) < 1e-12 else dy
        out[k] = _traverse(grid, ii.ravel(), jj.ravel(), dx, dy, max_cells, n).reshape(h, w)
    return out


def _axis(dv):
    """Step direction, distance between boundaries, distance to the first one."""
    if dv == 0.0:
        return 0, np.inf, np.inf
    return (1 if dv > 0 else -1), 1.0 / abs(dv), 0.5 / abs(dv)


def _traverse(grid, i, j, dx, dy, max_cells, n):
    h, w = grid.shape
    sx, tdx, tx0 = _axis(dx)
    sy, tdy, ty0 = _axis(dy)
    dist = np.where(grid[i, j] == 1, 0.0, np.inf)
    tx = np.full(n, tx0)
    ty = np.full(n, ty0)
    live = np.isinf(dist)
    eps = 1e-9
    while live.any():
        t = np.minimum(tx, ty)
        live &= t <= max_cells
        step_x = live & (tx <= t + eps)
        step_y = live & (ty <= t + eps)
        # At a corner, also look at the two side cells the ray touches.
        both = step_x & step_y
        for di, dj, mask in ((0, sx, step_x), (sy, 0, step_y), (sy, sx, both)):
            ci = np.clip(i + di, 0, h - 1)
            cj = np.clip(j + dj, 0, w - 1)
            hit = mask & (grid[ci, cj] == 1) & np.isinf(dist)
            dist[hit] = t[hit]
        i = np.where(step_y, i + sy, i)
        j = np.where(step_x, j + sx, j)
        tx = np.where(step_x, tx + tdx, tx)
        ty = np.where(step_y, ty + tdy, ty)
        live &= np.isinf(dist) & (i >= 0) & (i < h) & (j >= 0) & (j < w)
    return dist
