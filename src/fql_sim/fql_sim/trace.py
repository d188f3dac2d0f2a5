"""Walls traced out of an occupancy grid and straightened into segments: the boundary
between free and blocked cells, followed around each free region, then simplified
(Ramer-Douglas-Peucker) so that a slanted wall, a staircase of cell faces in the grid,
becomes the one plane it is."""

import math

import numba
import numpy as np

# A cell's four sides, a row each: the neighbour beyond it (di, dj), and the edge's start
# and end corners relative to the cell's (column, row), so that the cell lies on the
# edge's left.
_SIDES = np.array([(-1, 0, 0, 0, 1, 0), (1, 0, 1, 1, 0, 1), (0, -1, 0, 1, 0, 0),
                   (0, 1, 1, 0, 1, 1)], dtype=np.int64)


def wall_segments(blocked, resolution=1.0, origin=(0.0, 0.0, 0.0), tolerance=1.0):
    """(S, 4) x0, y0, x1, y1 in metres of the walls of blocked (H, W) bool, row 0 at
    the origin's y (fql_sim.ros_map.RosMap); outside the grid is blocked. A polyline
    is straightened wherever it stays within tolerance cells of a straight line."""
    points, ends = _loops(np.asarray(blocked, dtype=bool))
    if not len(ends):
        return np.zeros((0, 4))
    cells = _straightened(points, ends, float(tolerance)).reshape(-1, 2) * resolution
    x0, y0, yaw = origin
    c, s = math.cos(yaw), math.sin(yaw)
    xy = np.column_stack([x0 + c * cells[:, 0] - s * cells[:, 1],
                          y0 + s * cells[:, 0] + c * cells[:, 1]])
    return xy.reshape(-1, 4)


def _loops(blocked):
    """Closed loops of grid corners (x = column, y = row) around each free region, its
    free cells on the left: (points (P, 2), where each loop ends)."""
    x0, y0, x1, y1 = _faces(np.ascontiguousarray(blocked))
    return _walk(x0, y0, x1, y1, blocked.shape[1] + 1, blocked.shape[0] + 1)


@numba.njit(cache=True)
def _faces(blocked):
    """The boundary's unit edges (x0, y0, x1, y1): each free cell's sides that face a
    blocked cell (or the outside), cell by cell row by row and side by side in _SIDES'
    order (compiled: as array shifts this was half of tracing a map)."""
    h, w = blocked.shape
    out = np.empty((4, 4 * h * w), dtype=np.int64)
    n = 0
    for i in range(h):
        for j in range(w):
            if blocked[i, j]:
                continue
            for k in range(4):
                a, b = i + _SIDES[k, 0], j + _SIDES[k, 1]
                if a < 0 or a >= h or b < 0 or b >= w or blocked[a, b]:
                    out[0, n], out[1, n] = j + _SIDES[k, 2], i + _SIDES[k, 3]
                    out[2, n], out[3, n] = j + _SIDES[k, 4], i + _SIDES[k, 5]
                    n += 1
    return out[0, :n], out[1, :n], out[2, :n], out[3, :n]


@numba.njit(cache=True)
def _walk(x0, y0, x1, y1, width, height):
    """_loops' loops, (points (P, 2), where each loop ends), from the unit
    edges (x0, y0) -> (x1, y1) on a (width, height) lattice of corners: each loop from
    the first corner, in the edges' order, that has an edge left (compiled: in Python
    this was a quarter of a greedy evaluation's time on new maps)."""
    n = len(x0)
    out = np.full((width * height, 2), -1, dtype=np.int64)  # each corner's edges, in order
    first = np.full(width * height, n, dtype=np.int64)  # where a corner's first edge is
    for e in range(n):
        c = y0[e] * width + x0[e]
        out[c, 0 if out[c, 0] < 0 else 1] = e
        first[c] = min(first[c], e)
    points = np.empty((n, 2))
    ends = np.empty(n, dtype=np.int64)
    p = loops = 0
    for e in range(n):  # the corners in the order of their first edges
        start = y0[e] * width + x0[e]
        if first[start] != e:
            continue
        while out[start, 0] >= 0 or out[start, 1] >= 0:
            here, fx, fy = start, 0, 0
            while True:
                k = _next(out[here], x0, y0, x1, y1, fx, fy)
                out[here, 0 if out[here, 0] == k else 1] = -1
                points[p, 0], points[p, 1] = x0[k], y0[k]
                p += 1
                fx, fy = x1[k] - x0[k], y1[k] - y0[k]
                here = y1[k] * width + x1[k]
                if here == start:
                    break
            ends[loops] = p
            loops += 1
    return points[:p], ends[:loops]


@numba.njit(cache=True)
def _next(slots, x0, y0, x1, y1, fx, fy):
    """The edge a loop goes on by from a corner: its only one, or at a corner with two
    ways out (a saddle, where two boundaries touch) the first of left, straight and
    right that it has, so that the loop keeps to its own free cells (a 4-connected step
    cannot leave them diagonally)."""
    a, b = slots[0], slots[1]
    if a < 0 or b < 0:
        return a if a >= 0 else b
    for forward, left in ((0, 1), (1, 0), (0, -1)):
        dx, dy = forward * fx - left * fy, forward * fy + left * fx
        for e in (a, b):
            if x1[e] - x0[e] == dx and y1[e] - y0[e] == dy:
                return e
    return a


@numba.njit(cache=True)
def _straightened(points, ends, tolerance):
    """(S, 4) edges of every loop (points, each ends where ends says) straightened:
    Ramer-Douglas-Peucker keeps the runs that stay within tolerance of a straight line,
    and each corner is then where the lines fitted to its two runs meet (the
    staircase's own corners lie up to a cell off the wall)."""
    out = np.empty((len(points), 4))
    s, start = 0, 0
    for end in ends:
        loop = points[start:end]
        start = end
        corners = loop.copy() if len(loop) < 4 else _corners(loop, tolerance)
        m = len(corners)
        if m < 2:
            continue
        for k in range(m):
            out[s, 0], out[s, 1] = corners[k, 0], corners[k, 1]
            out[s, 2], out[s, 3] = corners[(k + 1) % m, 0], corners[(k + 1) % m, 1]
            s += 1
    return out[:s]


@numba.njit(cache=True)
def _corners(points, tolerance):
    """The corners of one closed loop of 4 points or more, straightened (_straightened;
    compiled: evaluation traces every new map, and in Python this was half its time)."""
    n = len(points)
    # Anchored at two extreme points (kept whatever the tolerance), not at where the
    # walk began, which may lie in the middle of a wall.
    a = _farthest(points, 0, n)
    closed = np.empty((n + 1, 2))
    closed[:n - a] = points[a:]
    closed[n - a:n] = points[:a]
    closed[n] = closed[0]
    b = _farthest(closed, 0, n)
    anchor = _wall_ends(closed[:n])
    anchor[0] = anchor[b] = True
    at = np.append(np.flatnonzero(anchor), n)
    keep = np.zeros(n + 1, dtype=np.bool_)
    for k in range(len(at) - 1):
        _rdp(closed, at[k], at[k + 1], tolerance, keep)
    kept = np.flatnonzero(keep[:n])
    m = len(kept)
    if m < 3:
        return closed[kept]
    lines = np.empty((m, 4))  # centroid x, y and unit direction of each run's line
    for k in range(m):
        last = kept[k + 1] if k + 1 < m else n
        lines[k] = _fit(closed[kept[k]:last + 1])
    out = np.empty((m, 2))
    for k in range(m):
        out[k] = _meet(lines[k - 1], lines[k], closed[kept[k]], tolerance)
    return out


@numba.njit(cache=True)
def _wall_ends(points):
    """(n,) bool: the two corners of each one-cell edge of the closed loop that it turns
    the same way at either end of, between straight runs of two cells or more: the end
    of a wall one cell thick, or a slot one cell wide. RDP at a tolerance of one cell
    would cut across it and tilt the far face. A staircase's turns alternate, and a bump
    in a slanted wall's raster has one-cell sides."""
    n = len(points)
    turn = np.empty(n)  # at each point: the cross product of the steps in and out
    for k in range(n):
        ax, ay = points[k, 0] - points[k - 1, 0], points[k, 1] - points[k - 1, 1]
        bx, by = points[(k + 1) % n, 0] - points[k, 0], points[(k + 1) % n, 1] - points[k, 1]
        turn[k] = ax * by - ay * bx
    end = np.zeros(n, dtype=np.bool_)
    for k in range(n):
        k1 = (k + 1) % n
        if turn[k] != 0.0 and turn[k] == turn[k1] and turn[k - 1] == 0.0 \
                and turn[(k + 2) % n] == 0.0:
            end[k] = end[k1] = True
    return end


@numba.njit(cache=True)
def _farthest(points, lo, hi):
    """The index in lo..hi-1 of the point farthest from points[lo] (the first of ties)."""
    best, at = -1.0, lo
    for k in range(lo, hi):
        d = np.hypot(points[k, 0] - points[lo, 0], points[k, 1] - points[lo, 1])
        if d > best:
            best, at = d, k
    return at


@numba.njit(cache=True)
def _rdp(points, lo, hi, tolerance, keep):
    """Marks in keep the indices lo..hi of points that Ramer-Douglas-Peucker keeps."""
    stack = [(lo, hi)]
    while stack:
        lo, hi = stack.pop()
        cx, cy = points[hi, 0] - points[lo, 0], points[hi, 1] - points[lo, 1]
        length = np.hypot(cx, cy)
        best, k = -1.0, lo
        for j in range(lo, hi + 1):
            rx, ry = points[j, 0] - points[lo, 0], points[j, 1] - points[lo, 1]
            d = abs(cx * ry - cy * rx) / length if length else np.hypot(rx, ry)
            if d > best:
                best, k = d, j
        if hi - lo < 2 or best <= tolerance:
            keep[lo] = keep[hi] = True
        else:
            stack.append((lo, k))
            stack.append((k, hi))


@numba.njit(cache=True)
def _fit(run):
    """(centroid x, y, unit direction x, y) of the least-squares line through a run's
    points: the principal axis of their scatter. A run along a row or a column of the
    grid, the most of them, gets its axis exactly."""
    cx, cy = run[:, 0].sum() / len(run), run[:, 1].sum() / len(run)
    sxx = syy = sxy = 0.0
    for k in range(len(run)):
        dx, dy = run[k, 0] - cx, run[k, 1] - cy
        sxx += dx * dx
        syy += dy * dy
        sxy += dx * dy
    if sxy == 0.0:
        return np.array([cx, cy, 1.0, 0.0]) if sxx >= syy else np.array([cx, cy, 0.0, 1.0])
    angle = 0.5 * math.atan2(2.0 * sxy, sxx - syy)
    return np.array([cx, cy, math.cos(angle), math.sin(angle)])


@numba.njit(cache=True)
def _meet(first, second, fallback, tolerance):
    """Where two fitted lines cross, or fallback when they are near parallel or cross
    further from it than the tolerance allows."""
    px, py, ux, uy = first
    qx, qy, vx, vy = second
    denom = ux * vy - uy * vx
    if abs(denom) < math.sin(math.radians(5.0)):
        return fallback.copy()
    t = ((qx - px) * vy - (qy - py) * vx) / denom
    x, y = px + t * ux, py + t * uy
    if np.hypot(x - fallback[0], y - fallback[1]) <= 2 * tolerance:
        return np.array([x, y])
    return fallback.copy()
