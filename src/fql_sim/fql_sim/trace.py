"""Walls traced out of an occupancy grid and straightened into segments: the boundary
between free and blocked cells, followed around each free region, then simplified
(Ramer-Douglas-Peucker) so that a slanted wall, a staircase of cell faces in the grid,
becomes the one plane it is."""

import math

import numpy as np

# Turns tried at a corner where two boundaries touch (a saddle), left first: the loop
# keeps to its own free cells, which a 4-connected step cannot leave diagonally.
_TURNS = ((0, 1), (1, 0), (0, -1))  # (forward, left) steps: left, straight, right
# A cell's four sides: (the neighbour beyond it, (di, dj)), and the edge's start and end
# corners relative to the cell's (column, row), so that the cell lies on the edge's left.
_SIDES = (((-1, 0), (0, 0), (1, 0)), ((1, 0), (1, 1), (0, 1)),
          ((0, -1), (0, 1), (0, 0)), ((0, 1), (1, 0), (1, 1)))


def wall_segments(blocked, resolution=1.0, origin=(0.0, 0.0, 0.0), tolerance=1.0):
    """(S, 4) x0, y0, x1, y1 in metres of the walls of blocked (H, W) bool, row 0 at
    the origin's y (fql_sim.ros_map.RosMap); outside the grid is blocked. A polyline
    is straightened wherever it stays within tolerance cells of a straight line."""
    loops = boundary_loops(np.asarray(blocked, dtype=bool))
    segments = [s for loop in loops for s in _pairs(_simplify(loop, tolerance))]
    if not segments:
        return np.zeros((0, 4))
    cells = np.array(segments, dtype=float).reshape(-1, 2) * resolution
    x0, y0, yaw = origin
    c, s = math.cos(yaw), math.sin(yaw)
    xy = np.column_stack([x0 + c * cells[:, 0] - s * cells[:, 1],
                          y0 + s * cells[:, 0] + c * cells[:, 1]])
    return xy.reshape(-1, 4)


def boundary_loops(blocked):
    """Closed loops of grid corners (x = column, y = row) around each free region, its
    free cells on the left."""
    pad = np.pad(blocked, 1, constant_values=True)
    free = ~pad[1:-1, 1:-1]
    # A free cell's side that faces a blocked one, cell by cell and side by side in
    # _SIDES' order: the boundary's edges, found by array shifts, not a loop over cells.
    faces = np.stack([free & pad[1 + di:pad.shape[0] - 1 + di, 1 + dj:pad.shape[1] - 1 + dj]
                      for (di, dj), _, _ in _SIDES], axis=-1)
    edges = {}
    for i, j, k in zip(*(a.tolist() for a in np.nonzero(faces)), strict=True):
        _, (sx, sy), (ex, ey) = _SIDES[k]
        edges.setdefault((j + sx, i + sy), []).append((j + ex, i + ey))
    loops = []
    while edges:
        start = here = next(iter(edges))
        loop, heading = [start], None
        while True:
            ends = edges[here]
            end = _turn(here, heading, ends) if heading and len(ends) > 1 else ends[0]
            ends.remove(end)
            if not ends:
                del edges[here]
            heading, here = (end[0] - here[0], end[1] - here[1]), end
            if here == start:
                break
            loop.append(here)
        loops.append(loop)
    return loops


def _turn(here, heading, ends):
    """Where a loop goes on at a corner with two ways out."""
    fx, fy = heading
    for forward, left in _TURNS:
        end = (here[0] + forward * fx - left * fy, here[1] + forward * fy + left * fx)
        if end in ends:
            return end
    return ends[0]


def _simplify(loop, tolerance):
    """The closed loop's corners: Ramer-Douglas-Peucker keeps the runs that stay within
    tolerance of a straight line, and each corner is then where the lines fitted to its
    two runs meet (the staircase's own corners lie up to a cell off the wall)."""
    points = np.array(loop, dtype=float)
    if len(points) < 4:
        return points
    # Anchored at two extreme points (kept whatever the tolerance), not at where the
    # walk began, which may lie in the middle of a wall.
    a = int(np.argmax(np.hypot(*(points - points[0]).T)))
    points = np.roll(points, -a, axis=0)
    b = int(np.argmax(np.hypot(*(points - points[0]).T)))
    closed = np.vstack([points, points[:1]])
    kept = _rdp(closed, 0, b, tolerance)[:-1] + _rdp(closed, b, len(points), tolerance)[:-1]
    if len(kept) < 3:
        return points[kept]
    lines = [_fit(closed[kept[k]:(kept[k + 1] if k + 1 < len(kept) else len(points)) + 1])
             for k in range(len(kept))]
    return np.array([_meet(lines[k - 1], lines[k], points[kept[k]], tolerance)
                     for k in range(len(kept))])


def _rdp(points, lo, hi, tolerance):
    """Indices lo..hi of points that Ramer-Douglas-Peucker keeps."""
    start, end = points[lo], points[hi]
    chord = end - start
    length = math.hypot(*chord)
    rel = points[lo:hi + 1] - start
    dist = (np.abs(chord[0] * rel[:, 1] - chord[1] * rel[:, 0]) / length if length
            else np.hypot(rel[:, 0], rel[:, 1]))
    k = lo + int(np.argmax(dist))
    if hi - lo < 2 or dist[k - lo] <= tolerance:
        return [lo, hi]
    return _rdp(points, lo, k, tolerance)[:-1] + _rdp(points, k, hi, tolerance)


def _fit(run):
    """(centroid, unit direction) of the least-squares line through a run's points."""
    centre = run.mean(axis=0)
    _, _, vt = np.linalg.svd(run - centre)
    return centre, vt[0]


def _meet(first, second, fallback, tolerance):
    """Where two fitted lines cross, or fallback when they are near parallel or cross
    further from it than the tolerance allows."""
    (p, u), (q, v) = first, second
    denom = u[0] * v[1] - u[1] * v[0]
    if abs(denom) < math.sin(math.radians(5.0)):
        return fallback
    t = ((q - p)[0] * v[1] - (q - p)[1] * v[0]) / denom
    point = p + t * u
    return point if math.hypot(*(point - fallback)) <= 2 * tolerance else fallback


def _pairs(corners):
    """The closed polygon's edges as (x0, y0, x1, y1)."""
    if len(corners) < 2:
        return []
    return [(*corners[k], *corners[(k + 1) % len(corners)]) for k in range(len(corners))]
