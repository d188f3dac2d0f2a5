"""Exact distances from cell centres to the first obstacle along a ray.

A vectorised grid traversal (Amanatides and Woo): the distance is where the ray
enters the first occupied cell. A ray through the corner shared by two cells
touches both, so a corner counts as contact.
"""

import numpy as np

# What a ray hit: the face it crossed decides the angle of incidence; a corner (or an
# occupied origin) reflects back whatever the angle.
X_FACE, Y_FACE, CORNER = 0, 1, 2


def ray_table(grid, angles, max_cells):
    """Distances in cells, shape (len(angles),) + grid.shape; inf past max_cells.

    Occupied origin cells get 0.
    """
    return ray_hits(grid, angles, max_cells)[0]


def ray_hits(grid, angles, max_cells):
    """(distances in cells, hit kinds X_FACE / Y_FACE / CORNER), each of shape
    (len(angles),) + grid.shape; kinds are meaningless where distances are inf."""
    h, w = grid.shape
    ii, jj = np.mgrid[0:h, 0:w]
    n = ii.size
    dist = np.empty((len(angles), h, w))
    kind = np.empty((len(angles), h, w), dtype=np.int8)
    for k, angle in enumerate(angles):
        dx, dy = np.cos(angle), np.sin(angle)
        dx = 0.0 if abs(dx) < 1e-12 else dx
        dy = 0.0 if abs(dy) < 1e-12 else dy
        d, c = _traverse(grid, ii.ravel(), jj.ravel(), dx, dy, max_cells, n)
        dist[k], kind[k] = d.reshape(h, w), c.reshape(h, w)
    return dist, kind


def incidence_deg(angles, kind):
    """Angle between a ray and the normal of the face it hit (0 for corners); degrees.

    angles (A,) radians, kind (A, ...) -> (A, ...)."""
    a = np.asarray(angles, dtype=float).reshape((-1,) + (1,) * (np.ndim(kind) - 1))
    cos = np.where(kind == X_FACE, np.abs(np.cos(a)), np.abs(np.sin(a)))
    return np.where(kind == CORNER, 0.0, np.degrees(np.arccos(np.clip(cos, 0.0, 1.0))))


def _axis(dv):
    """Step direction, distance between boundaries, distance to the first one."""
    if dv == 0.0:
        return 0, np.inf, np.inf
    return (1 if dv > 0 else -1), 1.0 / abs(dv), 0.5 / abs(dv)


def _occupied(grid, i, j):
    h, w = grid.shape
    return grid[np.clip(i, 0, h - 1), np.clip(j, 0, w - 1)] == 1


def _traverse(grid, i, j, dx, dy, max_cells, n):
    h, w = grid.shape
    sx, tdx, tx0 = _axis(dx)
    sy, tdy, ty0 = _axis(dy)
    dist = np.where(grid[i, j] == 1, 0.0, np.inf)
    kind = np.full(n, CORNER, dtype=np.int8)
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
        occ_x = step_x & _occupied(grid, i, j + sx)
        occ_y = step_y & _occupied(grid, i + sy, j)
        occ_d = both & _occupied(grid, i + sy, j + sx)
        hit = (occ_x | occ_y | occ_d) & np.isinf(dist)
        dist[hit] = t[hit]
        # Through a corner point: two walls meeting, or a lone edge, reflect from any
        # angle; a wall that goes on past the point is still a flat face.
        at_point = np.where(occ_x & occ_y, CORNER, np.where(
            occ_x & occ_d, X_FACE, np.where(occ_y & occ_d, Y_FACE, CORNER)))
        kind[hit] = np.where(both, at_point, np.where(occ_x, X_FACE, Y_FACE))[hit]
        i = np.where(step_y, i + sy, i)
        j = np.where(step_x, j + sx, j)
        tx = np.where(step_x, tx + tdx, tx)
        ty = np.where(step_y, ty + tdy, ty)
        live &= np.isinf(dist) & (i >= 0) & (i < h) & (j >= 0) & (j < w)
    return dist, kind
