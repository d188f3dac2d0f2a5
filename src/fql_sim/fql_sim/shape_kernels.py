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
_MARGIN = 1e-9  # m: a screen skips only what the exact test after it would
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
    seg_normal: np.ndarray  # each segment's unit normal (0 for a point), and its box
    seg_box: np.ndarray  # (x low, y low, x high, y high): for the screens of echo's tests
    way_angle: np.ndarray  # each way's atan2, as _concave took it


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
    vert = flat([s.ends[0] for s in scenes], 2)
    ways = flat([s.ends[1] for s in scenes], 2)
    # Each vertex's ways, not each scene's.
    counts = np.concatenate([s.ends[2] for s in scenes] or [[]]).astype(np.int64)
    ways = (ways[0], np.cumsum(counts) - counts, counts)
    soft = [np.concatenate([getattr(s, f) for s in scenes]).astype(np.bool_) if scenes else
            np.zeros(0, np.bool_) for f in ('soft_segments', 'soft_circles', 'soft_vertices')]
    ends = seg[0].reshape(-1, 2, 2)
    along = ends[:, 1] - ends[:, 0]
    length = np.hypot(along[:, 0], along[:, 1])[:, None]
    normal = np.divide(along[:, ::-1] * (-1.0, 1.0), length, out=np.zeros_like(along),
                       where=length > 0)
    box = np.hstack([ends.min(axis=1), ends.max(axis=1)])
    return Packed(*seg, *circ, *vert, *ways, *soft, np.ascontiguousarray(normal), box,
                  _angles(ways[0]))


@numba.njit(cache=True, nogil=True)
def _angles(ways):
    out = np.empty(ways.shape[0])
    for k in range(ways.shape[0]):
        out[k] = math.atan2(ways[k, 1], ways[k, 0])
    return out


def echo_row(model):
    """An EchoModel's numbers in ECHO_FIELDS order."""
    return np.array([getattr(model, f) for f in ECHO_FIELDS], dtype=float)


@numba.njit(cache=True, nogil=True, inline='always')
def _segment_hit(pk, k, px, py, dx, dy):
    """Where the unit ray meets segment k, (t, t') along it, inf for none: where it
    crosses it, or both of its ends where the ray runs along it."""
    ax, ay = pk.seg[k, 0] - px, pk.seg[k, 1] - py
    ex, ey = pk.seg[k, 2] - pk.seg[k, 0], pk.seg[k, 3] - pk.seg[k, 1]
    denom = dx * ey - dy * ex
    if denom != 0.0:
        t = (ax * ey - ay * ex) / denom
        s = (ax * dy - ay * dx) / denom
        return (t if t >= 0.0 and -_EPS <= s <= 1.0 + _EPS else math.inf), math.inf
    if abs(ax * dy - ay * dx) <= _EPS * math.hypot(ex, ey):  # along its line
        t, u = ax * dx + ay * dy, (ax + ex) * dx + (ay + ey) * dy
        return (t if t >= 0.0 else math.inf), (u if u >= 0.0 else math.inf)
    return math.inf, math.inf


@numba.njit(cache=True, nogil=True, inline='always')
def _circle_hit(pk, k, px, py, dx, dy):
    """Where the unit ray meets circle k (0 from inside it), inf for nowhere."""
    fx, fy, r = px - pk.circ[k, 0], py - pk.circ[k, 1], pk.circ[k, 2]
    b = fx * dx + fy * dy
    q = fx * fx + fy * fy - r * r
    if q <= 0.0:
        return 0.0
    disc = b * b - q
    if disc >= 0.0:
        t = -b - math.sqrt(disc)
        if t >= 0.0:
            return t
    return math.inf


@numba.njit(cache=True, nogil=True, inline='always')
def _within(ax, ay, vx, vy, norm, cos_limit):
    """The direction (vx, vy), norm long, lies within the limit of the axis: its cosine
    is cos_limit (a cosine compare in place of fql_sim.echoes' arccos)."""
    return vx * ax + vy * ay >= cos_limit * norm


@numba.njit(cache=True, nogil=True)
def _in_sight(pk, m, px, py, tx, ty, r):
    """The target (tx, ty), r m away, is in sight: the ray's first shape (fql_sim.shapes
    .cast) lies at r - _SEEN or further. Only a shape whose box meets the sight line's can
    hide it; were none hit at all, every shape is asked whether the ray meets it further."""
    dx, dy = (tx - px) / r, (ty - py) / r
    box = (min(px, tx) - _MARGIN, min(py, ty) - _MARGIN, max(px, tx) + _MARGIN,
           max(py, ty) + _MARGIN)
    hit = _ray_hits(pk, m, px, py, dx, dy, r, box)
    return hit == 1 or hit == 0 and _ray_hits(pk, m, px, py, dx, dy, r, (
        -math.inf, -math.inf, math.inf, math.inf)) == 1


@numba.njit(cache=True, nogil=True)
def _ray_hits(pk, m, px, py, dx, dy, r, box):
    """What the unit ray meets among map m's shapes whose boxes overlap box: -1 a shape
    nearer than r - _SEEN, 1 only shapes further, 0 none."""
    hit = 0
    for k in range(pk.seg_first[m], pk.seg_first[m] + pk.seg_count[m]):
        if pk.seg_box[k, 0] > box[2] or pk.seg_box[k, 2] < box[0] or \
                pk.seg_box[k, 1] > box[3] or pk.seg_box[k, 3] < box[1]:
            continue
        t = min(_segment_hit(pk, k, px, py, dx, dy))
        if t < r - _SEEN:
            return -1
        hit = max(hit, int(t < math.inf))
    for k in range(pk.circ_first[m], pk.circ_first[m] + pk.circ_count[m]):
        cx, cy, c = pk.circ[k, 0], pk.circ[k, 1], pk.circ[k, 2]
        if cx - c > box[2] or cx + c < box[0] or cy - c > box[3] or cy + c < box[1]:
            continue
        t = _circle_hit(pk, k, px, py, dx, dy)
        if t < r - _SEEN:
            return -1
        hit = max(hit, int(t < math.inf))
    return hit


@numba.njit(cache=True, nogil=True)
def _concave(pk, v, ux, uy):
    """fql_sim.echoes.is_concave: the sector between vertex v's walls that holds the
    direction (ux, uy) is under 180 degrees."""
    first, count = pk.way_first[v], pk.way_count[v]
    if count < 2:
        return False
    look = math.atan2(uy, ux)
    upper, lower = math.inf, -math.inf
    low_a, high_a = math.inf, -math.inf
    for k in range(first, first + count):
        a = pk.way_angle[k]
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
    return echo_at(pk, m, px, py, heading, e, cones(e))


@numba.njit(cache=True, nogil=True)
def cones(e):
    """The cosines that echo_at's tests take of the row e: the beam's, its squared
    tangent, and the plane limit's at its widest (-2 where it may turn negative). Once a
    world: the three sonars share them."""
    plane, slope, top, beam = e[0], e[2], e[3], e[4]
    cos_top = math.cos(math.radians(top)) if plane >= 0.0 and slope >= 0.0 and top <= 90.0 \
        else -2.0
    return (math.cos(math.radians(beam)),
            math.tan(math.radians(beam)) ** 2 if beam < 90.0 else math.inf, cos_top)


@numba.njit(cache=True, nogil=True)
def echo_at(pk, m, px, py, heading, e, cone):
    """echo, given cones(e). Cheap screens (a plane's normal against the limit, a point
    ahead and inside the beam's cone) come before the exact tests, which decide."""
    plane, near, slope, top, edge_m, cyl_m, max_r = e[0], e[1], e[2], e[3], e[5], e[6], e[7]
    cos_beam, tan2_beam, cos_top = cone
    ax, ay = math.cos(heading), math.sin(heading)
    best = math.inf
    for k in range(pk.seg_first[m], pk.seg_first[m] + pk.seg_count[m]):
        x0, y0 = pk.seg[k, 0], pk.seg[k, 1]
        d = (px - x0) * pk.seg_normal[k, 0] + (py - y0) * pk.seg_normal[k, 1]
        along = -d * (pk.seg_normal[k, 0] * ax + pk.seg_normal[k, 1] * ay)
        if along < cos_top * abs(d) - _MARGIN or abs(d) - _MARGIN > min(max_r, best):
            continue
        ex, ey = pk.seg[k, 2] - x0, pk.seg[k, 3] - y0
        s = ((px - x0) * ex + (py - y0) * ey) / (ex * ex + ey * ey)
        if s < 0.0 or s > 1.0 or pk.seg_soft[k]:
            continue
        fx, fy = x0 + s * ex, y0 + s * ey
        r = math.hypot(fx - px, fy - py)
        if r <= 0.0 or r > max_r or r >= best:
            continue
        limit = math.radians(min(plane + slope * max(r - near, 0.0), top))
        if _within(ax, ay, fx - px, fy - py, r, math.cos(limit)) and \
                _in_sight(pk, m, px, py, fx, fy, r):
            best = r
    for v in range(pk.vert_first[m], pk.vert_first[m] + pk.vert_count[m]):
        vx, vy = pk.vert[v, 0] - px, pk.vert[v, 1] - py
        if not _ahead(ax, ay, vx, vy, 0.0, min(max_r, best), cos_beam, tan2_beam):
            continue
        r = math.hypot(vx, vy)
        if r <= 0.0 or r > max_r or r >= best or pk.vert_soft[v] or \
                not _within(ax, ay, vx, vy, r, cos_beam):
            continue
        if (r <= edge_m or _concave(pk, v, -vx / r, -vy / r)) and \
                _in_sight(pk, m, px, py, pk.vert[v, 0], pk.vert[v, 1], r):
            best = r
    for k in range(pk.circ_first[m], pk.circ_first[m] + pk.circ_count[m]):
        cx, cy = pk.circ[k, 0] - px, pk.circ[k, 1] - py
        if not _ahead(ax, ay, cx, cy, pk.circ[k, 2], min(cyl_m, max_r, best), cos_beam,
                      tan2_beam):
            continue
        centre = math.hypot(cx, cy)
        r = centre - pk.circ[k, 2]
        if r <= 0.0 or r > min(cyl_m, max_r) or r >= best or pk.circ_soft[k] or \
                not _within(ax, ay, cx, cy, centre, cos_beam):
            continue
        if _in_sight(pk, m, px, py, px + cx * r / centre, py + cy * r / centre, r):
            best = r
    return best


@numba.njit(cache=True, nogil=True, inline='always')
def _ahead(ax, ay, vx, vy, radius, reach, cos_beam, tan2_beam):
    """The screen for a point (vx, vy) from the sensor: ahead of it, no further than reach
    + radius along the axis, and inside the beam's cone (a cone of cosine cos_beam about
    the axis (ax, ay), tan2_beam its squared tangent)."""
    along = vx * ax + vy * ay
    if cos_beam > 0.0 and along <= 0.0:
        return False
    if along - radius - _MARGIN > reach:
        return False
    side = vx * ay - vy * ax
    return side * side <= tan2_beam * along * along * (1.0 + 1e-6) + _MARGIN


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
    the placed body, legs and body edges. Shapes beyond reach of the centre are skipped
    (a box's screen first), and the footprint is placed only once one is within it."""
    pb, pl, edges = scratch
    placed = False
    for k in range(pk.seg_first[m], pk.seg_first[m] + pk.seg_count[m]):
        if x < pk.seg_box[k, 0] - reach - _MARGIN or x > pk.seg_box[k, 2] + reach + _MARGIN \
                or y < pk.seg_box[k, 1] - reach - _MARGIN or \
                y > pk.seg_box[k, 3] + reach + _MARGIN:
            continue
        w = pk.seg[k]
        if _point_segment(x, y, w[0], w[1], w[2], w[3]) > reach:
            continue
        if not placed:
            _place(x, y, heading, body, legs, pb, pl, edges)
            placed = True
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
        if abs(cx - x) > reach + r + _MARGIN or abs(cy - y) > reach + r + _MARGIN or \
                math.hypot(cx - x, cy - y) > reach + r:
            continue
        if not placed:
            _place(x, y, heading, body, legs, pb, pl, edges)
            placed = True
        if _inside(cx, cy, pb):
            return True
        for i in range(pl.shape[0]):
            if _point_segment(cx, cy, pl[i, 0], pl[i, 1], pl[i, 2], pl[i, 3]) <= leg_radius + r:
                return True
        for i in range(edges.shape[0]):
            if _point_segment(cx, cy, edges[i, 0], edges[i, 1], edges[i, 2], edges[i, 3]) <= r:
                return True
    return False


@numba.njit(cache=True, nogil=True)
def _place(x, y, heading, body, legs, pb, pl, edges):
    """The footprint at the pose, in the scratch arrays."""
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
