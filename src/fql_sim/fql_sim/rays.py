"""Exact distances from points to the first obstacle along rays, on an occupancy grid.

A grid traversal (Amanatides and Woo), compiled with numba: the distance is where
the ray enters the first occupied cell. A ray through the corner shared by two cells
touches both, so a corner counts as contact. Coordinates are in cells: column u (x),
row v (y); the centre of cell (i, j) is (u, v) = (j + 0.5, i + 0.5).
"""

import numba
import numpy as np

# What a ray hit: the face it crossed decides the angle of incidence; a corner (or an
# occupied origin, or a face hit near its end: `edge`) reflects back whatever the angle.
X_FACE, Y_FACE, CORNER = 0, 1, 2
_EPS = 1e-9  # crossings closer than this are one: the ray passes through a grid point


def ray_table(grid, angles, max_cells):
    """Distances in cells from every cell centre, shape (len(angles),) + grid.shape;
    inf past max_cells. Occupied origin cells get 0."""
    return ray_hits(grid, angles, max_cells)[0]


def ray_hits(grid, angles, max_cells, edge=0.0):
    """`cast` from every cell centre along each angle: (distances, kinds), each of
    shape (len(angles),) + grid.shape."""
    h, w = grid.shape
    ii, jj = np.mgrid[0:h, 0:w]
    a = np.repeat(np.asarray(angles, dtype=float), h * w)
    u = np.tile(jj.ravel() + 0.5, len(angles))
    v = np.tile(ii.ravel() + 0.5, len(angles))
    dist, kind = cast(grid, u, v, a, max_cells, edge=edge)
    return dist.reshape(-1, h, w), kind.reshape(-1, h, w)


def cast(grid, u, v, angles, max_cells, row0=0, edge=0.0):
    """Rays from points (u, v) in cells along angles (radians, + towards +v), all of
    shape (R,): (distance in cells, hit kind X_FACE / Y_FACE / CORNER), each (R,).
    inf past max_cells (the kind is then CORNER and meaningless); 0 from an occupied cell.
    A face hit within `edge` cells of where it ends (an edge, or a corner into another
    wall) is a CORNER: edges diffract, and corners reflect, from any angle.

    row0 (ints, broadcast with the rest) shifts each ray's rows: maps stacked in one
    grid, each walled, are cast at once with the same numbers as one by one."""
    u, v, angles, row0 = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in (u, v, angles)), np.asarray(row0, dtype=np.int64))
    # Sines and cosines from numpy, not the kernel's libm: the tables keep their last bits.
    dx, dy = np.cos(angles.ravel()), np.sin(angles.ravel())
    dist = np.empty(dx.shape)
    kind = np.empty(dx.shape, dtype=np.int8)
    _cast(np.ascontiguousarray(grid, dtype=np.uint8), u.ravel(), v.ravel(), dx, dy,
          float(max_cells), row0.ravel(), float(edge), dist, kind)
    return dist, kind


@numba.njit(cache=True, nogil=True)
def _axis(d, frac):
    """Step direction, distance between crossings, distance to the first one."""
    if d == 0.0:
        return 0, np.inf, np.inf
    spacing = 1.0 / abs(d)
    return (1 if d > 0 else -1), spacing, (1.0 - frac if d > 0 else frac) * spacing


@numba.njit(cache=True, nogil=True)
def _occupied(grid, i, j):
    h, w = grid.shape
    return grid[min(max(i, 0), h - 1), min(max(j, 0), w - 1)] == 1


@numba.njit(cache=True, nogil=True)
def _cast(grid, u, v, dx, dy, max_cells, row0, edge, dist, kind):
    for r in range(len(u)):
        dist[r], kind[r] = cast_one(grid, u[r], v[r], dx[r], dy[r], max_cells, row0[r], edge)


@numba.njit(cache=True, nogil=True)
def _ends(grid, i, j, across_i, across_j, along_i, along_j, f, edge):
    """Whether a face of occupied cell (i, j), seen from the free cell across it
    (i + across_i, j + across_j), ends within edge of the hit, at fraction f along it:
    the wall does not go on flat past that end."""
    for side, near in ((-1, f <= edge), (1, f >= 1.0 - edge)):
        ni, nj = i + side * along_i, j + side * along_j
        if near and not (_occupied(grid, ni, nj)
                         and not _occupied(grid, ni + across_i, nj + across_j)):
            return True
    return False


@numba.njit(cache=True, nogil=True)
def cast_one(grid, u, v, dx, dy, max_cells, row0, edge=0.0):
    """One ray of `cast`: (distance in cells, hit kind)."""
    h, w = grid.shape
    j, i = int(np.floor(u)), int(np.floor(v))
    fx, fy = u - j, v - i
    i += row0
    if 0 <= i < h and 0 <= j < w and grid[i, j] == 1:
        return 0.0, CORNER
    ex = 0.0 if abs(dx) < 1e-12 else dx
    ey = 0.0 if abs(dy) < 1e-12 else dy
    sx, tdx, tx = _axis(ex, fx)
    sy, tdy, ty = _axis(ey, fy)
    while True:
        t = min(tx, ty)
        if t > max_cells:
            return np.inf, CORNER
        step_x, step_y = tx <= t + _EPS, ty <= t + _EPS
        occ_x = step_x and _occupied(grid, i, j + sx)
        occ_y = step_y and _occupied(grid, i + sy, j)
        occ_d = step_x and step_y and _occupied(grid, i + sy, j + sx)
        if occ_x or occ_y or occ_d:
            if not (step_x and step_y):
                if occ_x:  # the face of cell (i, j + sx), along v
                    f = v + t * dy - (i - row0)
                    end = edge > 0 and _ends(grid, i, j + sx, 0, -sx, 1, 0, f, edge)
                    return t, (CORNER if end else X_FACE)
                f = u + t * dx - j
                end = edge > 0 and _ends(grid, i + sy, j, -sy, 0, 0, 1, f, edge)
                return t, (CORNER if end else Y_FACE)
            if occ_x and occ_d and not occ_y:
                # Through a grid point, a wall that goes on past it is a flat face;
                # two walls meeting, or a lone edge, reflect from any angle.
                return t, X_FACE
            if occ_y and occ_d and not occ_x:
                return t, Y_FACE
            return t, CORNER
        if step_y:
            i, ty = i + sy, ty + tdy
        if step_x:
            j, tx = j + sx, tx + tdx
        if not (0 <= i < h and 0 <= j < w):
            return np.inf, CORNER


def incidence_deg(angles, kind):
    """Angle between a ray and the normal of the face it hit (0 for corners); degrees.

    angles in radians, of a shape that leads kind's: (A,) with kind (A, ...) -> (A, ...)."""
    a = np.asarray(angles, dtype=float)
    a = a.reshape(a.shape + (1,) * (np.ndim(kind) - a.ndim))
    cos = np.where(kind == X_FACE, np.abs(np.cos(a)), np.abs(np.sin(a)))
    return np.where(kind == CORNER, 0.0, np.degrees(np.arccos(np.clip(cos, 0.0, 1.0))))
