"""Exact distances from points to the first obstacle along rays, on an occupancy grid.

A grid traversal (Amanatides and Woo) done for all rays and all their boundary
crossings at once: the distance is where the ray enters the first occupied cell. A
ray through the corner shared by two cells touches both, so a corner counts as
contact. Coordinates are in cells: column u (x), row v (y); the centre of cell
(i, j) is (u, v) = (j + 0.5, i + 0.5).
"""

import numpy as np

# What a ray hit: the face it crossed decides the angle of incidence; a corner (or an
# occupied origin) reflects back whatever the angle.
X_FACE, Y_FACE, CORNER = 0, 1, 2
_EPS = 1e-9  # crossings closer than this are one: the ray passes through a grid point
_CHUNK = 1 << 15  # rays per pass: bounds the (rays, crossings) work arrays
_NEAR = 12.0  # cells: the first, short horizon of a cast


def ray_table(grid, angles, max_cells):
    """Distances in cells from every cell centre, shape (len(angles),) + grid.shape;
    inf past max_cells. Occupied origin cells get 0."""
    return ray_hits(grid, angles, max_cells)[0]


def ray_hits(grid, angles, max_cells):
    """`cast` from every cell centre along each angle: (distances, kinds), each of
    shape (len(angles),) + grid.shape."""
    h, w = grid.shape
    ii, jj = np.mgrid[0:h, 0:w]
    a = np.repeat(np.asarray(angles, dtype=float), h * w)
    u = np.tile(jj.ravel() + 0.5, len(angles))
    v = np.tile(ii.ravel() + 0.5, len(angles))
    dist, kind = cast(grid, u, v, a, max_cells)
    return dist.reshape(-1, h, w), kind.reshape(-1, h, w)


def cast(grid, u, v, angles, max_cells, row0=0):
    """Rays from points (u, v) in cells along angles (radians, + towards +v), all of
    shape (R,): (distance in cells, hit kind X_FACE / Y_FACE / CORNER), each (R,).
    inf past max_cells (the kind is then meaningless); 0 from an occupied cell.

    row0 (ints, broadcast with the rest) shifts each ray's rows: maps stacked in one
    grid, each walled, are cast at once with the same numbers as one by one."""
    u, v, angles, row0 = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in (u, v, angles)), np.asarray(row0, dtype=int))
    u, v, angles, row0 = u.ravel(), v.ravel(), angles.ravel(), row0.ravel()
    # Edge padding: a look past the border reads the border cell, as a clipped index would.
    padded = np.pad(np.asarray(grid) == 1, 1, mode='edge')
    dist = np.empty(u.shape)
    kind = np.empty(u.shape, dtype=np.int8)
    for s in range(0, u.size, _CHUNK):
        part = slice(s, s + _CHUNK)
        # Most rays hit near: many rays are cast over a short horizon first, the rest
        # again (a few rays cost the per-call overhead of two passes, not the work).
        near = _NEAR if u.size > 256 else max_cells
        d, k = _cast(padded, u[part], v[part], angles[part], min(max_cells, near), row0[part])
        far = np.flatnonzero(np.isinf(d)) if max_cells > near else []
        if len(far):
            p = np.arange(s, s + len(d))[far]
            d[far], k[far] = _cast(padded, u[p], v[p], angles[p], max_cells, row0[p])
        dist[part], kind[part] = d, k
    return dist, kind


def _axis(dv, frac, max_cells):
    """Step direction and the distances of the first crossings of one axis, (R, K):
    the running sum of the first crossing and the spacing, as a step-by-step
    traversal adds them up."""
    dv = np.where(np.abs(dv) < 1e-12, 0.0, dv)
    step = np.sign(dv).astype(int)
    with np.errstate(divide='ignore', invalid='ignore'):
        spacing = 1.0 / np.abs(dv)
        first = np.where(dv > 0, 1.0 - frac, frac) * spacing
    first = np.where(dv == 0, np.inf, first)
    k = int(np.ceil(max_cells)) + 2
    t = np.cumsum(np.column_stack([first] + [spacing] * (k - 1)), axis=1)
    return step, np.where(t <= max_cells, t, np.inf)


def _cast(padded, u, v, angles, max_cells, row0):
    h, w = padded.shape[0] - 2, padded.shape[1] - 2
    j0, i0 = np.floor(u).astype(int), np.floor(v).astype(int)
    sx, tx = _axis(np.cos(angles), u - j0, max_cells)
    sy, ty = _axis(np.sin(angles), v - i0, max_cells)
    i0 = i0 + row0
    # Every crossing of either axis, in order along the ray.
    order = np.argsort(np.concatenate([tx, ty], axis=1), axis=1)
    t = np.take_along_axis(np.concatenate([tx, ty], axis=1), order, 1)
    is_x = order < tx.shape[1]
    # An x and a y crossing at one point are one step through a corner.
    joined = np.zeros(t.shape, bool)
    with np.errstate(invalid='ignore'):
        joined[:, 1:] = (is_x[:, 1:] != is_x[:, :-1]) & (t[:, 1:] - t[:, :-1] <= _EPS)
    paired = np.zeros(t.shape, bool)
    paired[:, :-1] = joined[:, 1:]
    step_x = (is_x & ~joined) | (paired & ~is_x)
    step_y = (~is_x & ~joined) | (paired & is_x)
    # The cell a step starts from: the crossings before it.
    nx = np.cumsum(is_x, axis=1) - is_x - (joined & ~is_x)
    ny = np.cumsum(~is_x, axis=1) - ~is_x - (joined & is_x)
    sxc, syc = sx[:, None], sy[:, None]
    i = i0[:, None] + syc * ny
    j = j0[:, None] + sxc * nx
    inside = (i >= 0) & (i < h) & (j >= 0) & (j < w)
    live = ~joined & np.isfinite(t) & np.cumprod(inside, axis=1, dtype=bool)
    cell = (i + 1) * (w + 2) + j + 1  # in the padded grid
    flat = padded.ravel()
    occ_x = step_x & np.take(flat, cell + sxc, mode='clip')
    occ_y = step_y & np.take(flat, cell + syc * (w + 2), mode='clip')
    both = step_x & step_y
    occ_d = both & np.take(flat, cell + sxc + syc * (w + 2), mode='clip')
    hit = live & (occ_x | occ_y | occ_d)
    first = np.argmax(hit, axis=1)
    rows = np.arange(len(t))
    found = hit[rows, first]
    # Through a grid point: two walls meeting, or a lone edge, reflect from any angle;
    # a wall that goes on past the point is still a flat face.
    ox, oy, od = occ_x[rows, first], occ_y[rows, first], occ_d[rows, first]
    at_point = np.where(ox & oy, CORNER, np.where(ox & od, X_FACE,
                                                  np.where(oy & od, Y_FACE, CORNER)))
    kind = np.where(both[rows, first], at_point, np.where(ox, X_FACE, Y_FACE))
    dist = np.where(found, t[rows, first], np.inf)
    inside0 = (i0 >= 0) & (i0 < h) & (j0 >= 0) & (j0 < w)
    origin = inside0 & np.take(flat, (i0 + 1) * (w + 2) + j0 + 1, mode='clip')
    dist = np.where(origin, 0.0, dist)
    kind = np.where(origin | ~found, CORNER, kind).astype(np.int8)
    return dist, kind


def incidence_deg(angles, kind):
    """Angle between a ray and the normal of the face it hit (0 for corners); degrees.

    angles in radians, of a shape that leads kind's: (A,) with kind (A, ...) -> (A, ...)."""
    a = np.asarray(angles, dtype=float)
    a = a.reshape(a.shape + (1,) * (np.ndim(kind) - a.ndim))
    cos = np.where(kind == X_FACE, np.abs(np.cos(a)), np.abs(np.sin(a)))
    return np.where(kind == CORNER, 0.0, np.degrees(np.arccos(np.clip(cos, 0.0, 1.0))))
