"""fql_sim.shapes, fql_sim.echoes and fql_sim.body compiled, for many worlds at once:
the same rays, echoes and contacts (their tests hold both to one answer), a world a
loop pass instead of numpy arrays a call.

Scenes are packed into flat arrays (`pack`): map m owns segments seg_first[m] to
seg_first[m] + seg_count[m], and likewise its circles and its vertices; the walls that
end at vertex v are ways[way_first[v]:way_first[v] + way_count[v]].
"""

import math
from typing import NamedTuple

import numba
import numpy as np

_EPS = 1e-12  # fql_sim.shapes': hits this close to a segment's end are at its vertex
_SEEN = 1e-6  # fql_sim.echoes': a target is in sight when the ray stops this close to it
# An EchoModel as a row of numbers, the box's draws per world (fql_sim.echoes).
ECHO_FIELDS = ('plane_deg', 'plane_near_m', 'plane_slope_deg_per_m', 'plane_max_deg',
               'beam_deg', 'edge_m', 'cylinder_m', 'max_range_m')


class Packed(NamedTuple):
    seg: np.ndarray
    seg_first: np.ndarray
    seg_count: np.ndarray
    circ: np.ndarray
    circ_first: np.ndarray
    circ_count: np.ndarray
    vert: np.ndarray
    vert_first: np.ndarray
    vert_count: np.ndarray
    ways: np.ndarray
    way_first: np.ndarray
    way_count: np.ndarray
    seg_soft: np.ndarray  # fabric: no echo (fql_sim.shapes.Shapes' soft_segments), and
    circ_soft: np.ndarray  # the same for circles, and vertices where a soft segment ends
    vert_soft: np.ndarray


def pack(scenes):
    """The Packed arrays of a list of fql_sim.shapes.Shapes."""
    def flat(parts, width):
        counts = np.array([len(p) for p in parts], dtype=np.int64)
        first = np.cumsum(counts) - counts
        rows = np.concatenate([np.asarray(p, float).reshape(-1, width) for p in parts]) \
            if parts else np.zeros((0, width))
        return np.ascontiguousarray(rows), first, counts

    seg = flat([s.segments for s in scenes], 4)
    circ = flat([s.circles for s in scenes], 3)
    vert = flat([s.vertices[0] for s in scenes], 2)
    ways = flat([w for s in scenes for w in s.vertices[1]], 2)
    soft = [np.concatenate([getattr(s, f) for s in scenes]).astype(np.bool_) if scenes else
            np.zeros(0, np.bool_) for f in ('soft_segments', 'soft_circles', 'soft_vertices')]
    return Packed(*seg, *circ, *vert, *ways, *soft)


def echo_row(model):
    """An EchoModel's numbers in ECHO_FIELDS order."""
    return np.array([getattr(model, f) for f in ECHO_FIELDS], dtype=float)


@numba.njit(cache=True, nogil=True)
def nearest(pk, m, px, py, dx, dy):
    """The distance along the unit ray (px, py) + t (dx, dy) to the first shape of map m
    (inf if none), as fql_sim.shapes.cast measures it."""
    best = math.inf
    for k in range(pk.seg_first[m], pk.seg_first[m] + pk.seg_count[m]):
        ax, ay = pk.seg[k, 0] - px, pk.seg[k, 1] - py
        ex, ey = pk.seg[k, 2] - pk.seg[k, 0], pk.seg[k, 3] - pk.seg[k, 1]
        denom = dx * ey - dy * ex
        if denom != 0.0:
            t = (ax * ey - ay * ex) / denom
            s = (ax * dy - ay * dx) / denom
            if t >= 0.0 and -_EPS <= s <= 1.0 + _EPS and t < best:
                best = t
        elif abs(ax * dy - ay * dx) <= _EPS * math.hypot(ex, ey):  # along its line
            for t in (ax * dx + ay * dy, (ax + ex) * dx + (ay + ey) * dy):
                if 0.0 <= t < best:
                    best = t
    for k in range(pk.circ_first[m], pk.circ_first[m] + pk.circ_count[m]):
        fx, fy, r = px - pk.circ[k, 0], py - pk.circ[k, 1], pk.circ[k, 2]
        b = fx * dx + fy * dy
        q = fx * fx + fy * fy - r * r
        if q <= 0.0:
            return 0.0
        disc = b * b - q
        if disc >= 0.0:
            t = -b - math.sqrt(disc)
            if 0.0 <= t < best:
                best = t
    return best


@numba.njit(cache=True, nogil=True, inline='always')
def _within(ax, ay, vx, vy, norm, cos_limit):
    """The direction (vx, vy), norm long, lies within the limit of the axis: its cosine
    is cos_limit (a cosine compare in place of fql_sim.echoes' arccos)."""
    return vx * ax + vy * ay >= cos_limit * norm


@numba.njit(cache=True, nogil=True)
def _heard_better(pk, m, px, py, tx, ty, r, best):
    """r if the target (tx, ty), r m away and nearer than best, is in sight; else best."""
    if r >= best:
        return best
    t = nearest(pk, m, px, py, (tx - px) / r, (ty - py) / r)
    return r if math.isfinite(t) and t >= r - _SEEN else best


@numba.njit(cache=True, nogil=True)
def _concave(pk, v, ux, uy):
    """fql_sim.echoes.is_concave: the sector between vertex v's walls that holds the
    direction (ux, uy) is under 180 degrees."""
    look = math.atan2(uy, ux)
    first, count = pk.way_first[v], pk.way_count[v]
    if count < 2:
        return False
    upper, lower = math.inf, -math.inf
    low_a, high_a = math.inf, -math.inf
    for k in range(first, first + count):
        a = math.atan2(pk.ways[k, 1], pk.ways[k, 0])
        low_a, high_a = min(low_a, a), max(high_a, a)
        if a > look:
            upper = min(upper, a)
        else:
            lower = max(lower, a)
    if upper == math.inf:
        upper = low_a + 2 * math.pi
    if lower == -math.inf:
        lower = high_a - 2 * math.pi
    return upper - lower < math.pi - 1e-9


@numba.njit(cache=True, nogil=True)
def echo(pk, m, px, py, heading, e):
    """fql_sim.echoes.echo's range for a sensor at (px, py) facing heading on map m,
    e the EchoModel's row (ECHO_FIELDS): the nearest echo in sight, or inf."""
    plane, near, slope, top, beam, edge_m, cyl_m, max_r = (
        e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7])
    ax, ay = math.cos(heading), math.sin(heading)
    cos_beam = math.cos(math.radians(beam))
    best = math.inf
    for k in range(pk.seg_first[m], pk.seg_first[m] + pk.seg_count[m]):
        x0, y0 = pk.seg[k, 0], pk.seg[k, 1]
        ex, ey = pk.seg[k, 2] - x0, pk.seg[k, 3] - y0
        s = ((px - x0) * ex + (py - y0) * ey) / (ex * ex + ey * ey)
        if s < 0.0 or s > 1.0 or pk.seg_soft[k]:
            continue
        fx, fy = x0 + s * ex, y0 + s * ey
        r = math.hypot(fx - px, fy - py)
        if r <= 0.0 or r > max_r or r >= best:
            continue
        limit = math.radians(min(plane + slope * max(r - near, 0.0), top))
        if _within(ax, ay, fx - px, fy - py, r, math.cos(limit)):
            best = _heard_better(pk, m, px, py, fx, fy, r, best)
    for v in range(pk.vert_first[m], pk.vert_first[m] + pk.vert_count[m]):
        vx, vy = pk.vert[v, 0], pk.vert[v, 1]
        r = math.hypot(vx - px, vy - py)
        if r <= 0.0 or r > max_r or r >= best or pk.vert_soft[v] or \
                not _within(ax, ay, vx - px, vy - py, r, cos_beam):
            continue
        if r <= edge_m or _concave(pk, v, (px - vx) / r, (py - vy) / r):
            best = _heard_better(pk, m, px, py, vx, vy, r, best)
    for k in range(pk.circ_first[m], pk.circ_first[m] + pk.circ_count[m]):
        cx, cy = pk.circ[k, 0] - px, pk.circ[k, 1] - py
        centre = math.hypot(cx, cy)
        r = centre - pk.circ[k, 2]
        if r <= 0.0 or r > min(cyl_m, max_r) or r >= best or pk.circ_soft[k] or \
                not _within(ax, ay, cx, cy, centre, cos_beam):
            continue
        best = _heard_better(pk, m, px, py, px + cx * r / centre, py + cy * r / centre, r, best)
    return best


@numba.njit(cache=True, nogil=True, inline='always')
def _point_segment(px, py, x0, y0, x1, y1):
    ex, ey = x1 - x0, y1 - y0
    s = min(max(((px - x0) * ex + (py - y0) * ey) / (ex * ex + ey * ey), 0.0), 1.0)
    return math.hypot(px - x0 - s * ex, py - y0 - s * ey)


@numba.njit(cache=True, nogil=True)
def room(pk, m, x, y):
    """fql_sim.scene.clearance for one point: the distance from (x, y) to the nearest
    shape of map m (inf if none)."""
    best = math.inf
    for k in range(pk.seg_first[m], pk.seg_first[m] + pk.seg_count[m]):
        w = pk.seg[k]
        best = min(best, _point_segment(x, y, w[0], w[1], w[2], w[3]))
    for k in range(pk.circ_first[m], pk.circ_first[m] + pk.circ_count[m]):
        best = min(best, math.hypot(pk.circ[k, 0] - x, pk.circ[k, 1] - y) - pk.circ[k, 2])
    return best


@numba.njit(cache=True, nogil=True)
def _segments_apart(u, v):
    """fql_sim.body.segment_distances for one pair: 0 where they cross."""
    rx, ry = u[2] - u[0], u[3] - u[1]
    sx, sy = v[2] - v[0], v[3] - v[1]
    qx, qy = v[0] - u[0], v[1] - u[1]
    denom = rx * sy - ry * sx
    if denom != 0.0:
        t = (qx * sy - qy * sx) / denom
        w = (qx * ry - qy * rx) / denom
        if 0.0 <= t <= 1.0 and 0.0 <= w <= 1.0:
            return 0.0
    return min(min(_point_segment(u[0], u[1], v[0], v[1], v[2], v[3]),
                   _point_segment(u[2], u[3], v[0], v[1], v[2], v[3])),
               min(_point_segment(v[0], v[1], u[0], u[1], u[2], u[3]),
                   _point_segment(v[2], v[3], u[0], u[1], u[2], u[3])))


@numba.njit(cache=True, nogil=True)
def _inside(px, py, poly):
    """Even-odd: the point inside the polygon (K, 2)."""
    odd = False
    k = poly.shape[0]
    for i in range(k):
        x0, y0 = poly[i, 0], poly[i, 1]
        x1, y1 = poly[(i + 1) % k, 0], poly[(i + 1) % k, 1]
        if (y0 > py) != (y1 > py) and px < x0 + (py - y0) * (x1 - x0) / (y1 - y0):
            odd = not odd
    return odd


@numba.njit(cache=True, nogil=True)
def touches(pk, m, x, y, heading, body, legs, leg_radius, reach, scratch):
    """fql_sim.body.touches: the footprint (body (6, 2), legs (6, 4) in the body frame)
    at the pose touches a shape of map m. scratch: (6, 2) and (6, 4) and (6, 4) arrays for
    the placed body, legs and body edges. Shapes beyond reach of the centre are skipped."""
    pb, pl, edges = scratch
    c, s = math.cos(heading), math.sin(heading)
    for i in range(body.shape[0]):
        pb[i, 0] = x + c * body[i, 0] - s * body[i, 1]
        pb[i, 1] = y + s * body[i, 0] + c * body[i, 1]
    for i in range(legs.shape[0]):
        for j in (0, 2):
            pl[i, j] = x + c * legs[i, j] - s * legs[i, j + 1]
            pl[i, j + 1] = y + s * legs[i, j] + c * legs[i, j + 1]
    for i in range(body.shape[0]):
        j = (i + 1) % body.shape[0]
        edges[i, 0], edges[i, 1], edges[i, 2], edges[i, 3] = pb[i, 0], pb[i, 1], pb[j, 0], pb[j, 1]
    for k in range(pk.seg_first[m], pk.seg_first[m] + pk.seg_count[m]):
        w = pk.seg[k]
        if _point_segment(x, y, w[0], w[1], w[2], w[3]) > reach:
            continue
        for i in range(pl.shape[0]):
            if _segments_apart(pl[i], w) <= leg_radius:
                return True
        for i in range(edges.shape[0]):
            if _segments_apart(edges[i], w) == 0.0:
                return True
        if _inside(w[0], w[1], pb):
            return True
    for k in range(pk.circ_first[m], pk.circ_first[m] + pk.circ_count[m]):
        cx, cy, r = pk.circ[k, 0], pk.circ[k, 1], pk.circ[k, 2]
        if math.hypot(cx - x, cy - y) > reach + r:
            continue
        if _inside(cx, cy, pb):
            return True
        for i in range(pl.shape[0]):
            if _point_segment(cx, cy, pl[i, 0], pl[i, 1], pl[i, 2], pl[i, 3]) <= leg_radius + r:
                return True
        for i in range(edges.shape[0]):
            if _point_segment(cx, cy, edges[i, 0], edges[i, 1], edges[i, 2], edges[i, 3]) <= r:
                return True
    return False


def scratch_for(footprint):
    return (np.empty_like(footprint.body), np.empty_like(footprint.legs),
            np.empty((len(footprint.body), 4)))
