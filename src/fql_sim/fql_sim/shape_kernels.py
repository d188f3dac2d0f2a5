"""fql_sim.shapes, fql_sim.echoes and fql_sim.body compiled, for many worlds at once:
the same rays, echoes and contacts (their tests hold both to one answer), a world a
loop pass instead of numpy arrays a call.

Scenes are packed into a few wide arrays (`pack`): numba counts a reference up and down,
atomically, for every array a compiled function is handed, and with one array a field
those counts were half of an echo's time. Map m owns segments index[m, 0] to index[m, 0]
+ index[m, 1], circles index[m, 2:4] and vertices index[m, 4:6] likewise; the walls that
end at vertex v are way_angle[vert_ways[v, 0]:vert_ways[v, 0] + vert_ways[v, 1]]. The
hot helpers take the shapes' numbers, not the arrays.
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
# Packed.seg's columns: the ends, the unit normal (0 for a point), the box (x low, y low,
# x high, y high: for the screens of echo's tests), and 1 for fabric (no echo:
# fql_sim.shapes.Shapes' soft_segments). Packed.circ's: x, y, radius, soft; Packed.vert's:
# x, y, soft (where a soft segment ends).
NX, NY, LOW_X, LOW_Y, HIGH_X, HIGH_Y, SOFT = range(4, 11)
CIRCLE_SOFT, VERTEX_SOFT = 3, 2


class Packed(NamedTuple):
    seg: np.ndarray  # (S, 11)
    circ: np.ndarray  # (C, 4)
    vert: np.ndarray  # (V, 3)
    way_angle: np.ndarray  # (W,): each way's atan2, as _concave took it
    vert_ways: np.ndarray  # (V, 2): a vertex's first way, and their count
    index: np.ndarray  # (M, 6): a map's first segment and count, circle, vertex


def pack(scenes):
    """The Packed arrays of a list of fql_sim.shapes.Shapes."""
    def flat(parts, width):
        counts = np.array([len(p) for p in parts], dtype=np.int64)
        first = np.cumsum(counts) - counts
        rows = np.concatenate([np.asarray(p, float).reshape(-1, width) for p in parts]) \
            if parts else np.zeros((0, width))
        return rows, first, counts

    def soft(field):
        return np.concatenate([getattr(s, field) for s in scenes]).astype(float) if scenes \
            else np.zeros(0)

    seg, seg_first, seg_count = flat([s.segments for s in scenes], 4)
    circ, circ_first, circ_count = flat([s.circles for s in scenes], 3)
    vert, vert_first, vert_count = flat([s.ends[0] for s in scenes], 2)
    ways = flat([s.ends[1] for s in scenes], 2)[0]
    # Each vertex's ways, not each scene's.
    counts = np.concatenate([s.ends[2] for s in scenes] or [[]]).astype(np.int64)
    ends = seg.reshape(-1, 2, 2)
    along = ends[:, 1] - ends[:, 0]
    length = np.hypot(along[:, 0], along[:, 1])[:, None]
    normal = np.divide(along[:, ::-1] * (-1.0, 1.0), length, out=np.zeros_like(along),
                       where=length > 0)
    box = np.hstack([ends.min(axis=1), ends.max(axis=1)])
    return Packed(
        np.ascontiguousarray(np.column_stack([seg, normal, box, soft('soft_segments')])),
        np.ascontiguousarray(np.column_stack([circ, soft('soft_circles')])),
        np.ascontiguousarray(np.column_stack([vert, soft('soft_vertices')])),
        _angles(np.ascontiguousarray(ways)),
        np.column_stack([np.cumsum(counts) - counts, counts]),
        np.column_stack([seg_first, seg_count, circ_first, circ_count, vert_first,
                         vert_count]))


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
def _crossing(qx, qy, rx, ry, sx, sy):
    """Where the lines t r and q + w s meet: (r x s, t, w), t and w inf where the lines
    are parallel (r x s = 0)."""
    denom = rx * sy - ry * sx
    if denom == 0.0:
        return denom, math.inf, math.inf
    return denom, (qx * sy - qy * sx) / denom, (qx * ry - qy * rx) / denom


@numba.njit(cache=True, nogil=True, inline='always')
def _segment_hit(x0, y0, x1, y1, px, py, dx, dy):
    """Where the unit ray meets the segment, (t, t') along it, inf for none: where it
    crosses it, or both of its ends where the ray runs along it."""
    ax, ay = x0 - px, y0 - py
    ex, ey = x1 - x0, y1 - y0
    denom, t, s = _crossing(ax, ay, dx, dy, ex, ey)
    if denom != 0.0:
        return (t if t >= 0.0 and -_EPS <= s <= 1.0 + _EPS else math.inf), math.inf
    if abs(ax * dy - ay * dx) <= _EPS * math.hypot(ex, ey):  # along its line
        t, u = ax * dx + ay * dy, (ax + ex) * dx + (ay + ey) * dy
        return (t if t >= 0.0 else math.inf), (u if u >= 0.0 else math.inf)
    return math.inf, math.inf


@numba.njit(cache=True, nogil=True, inline='always')
def _circle_hit(cx, cy, r, px, py, dx, dy):
    """Where the unit ray meets the circle (0 from inside it), inf for nowhere."""
    fx, fy = px - cx, py - cy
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
def _in_sight(seg, circ, bounds, px, py, tx, ty, r):
    """The target (tx, ty), r m away, is in sight: the ray's first shape (fql_sim.shapes
    .cast) lies at r - _SEEN or further. bounds: the map's segments' and circles' rows,
    (first, end, first, end). Only a shape whose box meets the sight line's can hide it;
    were none hit at all, every shape is asked whether the ray meets it further."""
    dx, dy = (tx - px) / r, (ty - py) / r
    box = (min(px, tx) - _MARGIN, min(py, ty) - _MARGIN, max(px, tx) + _MARGIN,
           max(py, ty) + _MARGIN)
    hit = _ray_hits(seg, circ, bounds, px, py, dx, dy, r, box)
    return hit == 1 or hit == 0 and _ray_hits(seg, circ, bounds, px, py, dx, dy, r, (
        -math.inf, -math.inf, math.inf, math.inf)) == 1


@numba.njit(cache=True, nogil=True)
def _ray_hits(seg, circ, bounds, px, py, dx, dy, r, box):
    """What the unit ray meets among the shapes of bounds whose boxes overlap box: -1 a
    shape nearer than r - _SEEN, 1 only shapes further, 0 none."""
    hit = 0
    for k in range(bounds[0], bounds[1]):
        if seg[k, LOW_X] > box[2] or seg[k, HIGH_X] < box[0] or \
                seg[k, LOW_Y] > box[3] or seg[k, HIGH_Y] < box[1]:
            continue
        t = min(_segment_hit(seg[k, 0], seg[k, 1], seg[k, 2], seg[k, 3], px, py, dx, dy))
        if t < r - _SEEN:
            return -1
        hit = max(hit, int(t < math.inf))
    for k in range(bounds[2], bounds[3]):
        cx, cy, c = circ[k, 0], circ[k, 1], circ[k, 2]
        if cx - c > box[2] or cx + c < box[0] or cy - c > box[3] or cy + c < box[1]:
            continue
        t = _circle_hit(cx, cy, c, px, py, dx, dy)
        if t < r - _SEEN:
            return -1
        hit = max(hit, int(t < math.inf))
    return hit


@numba.njit(cache=True, nogil=True)
def _concave(way_angle, first, count, ux, uy):
    """fql_sim.echoes.is_concave: the sector between a vertex's walls (way_angle[first:
    first + count]) that holds the direction (ux, uy) is under 180 degrees."""
    if count < 2:
        return False
    look = math.atan2(uy, ux)
    upper, lower = math.inf, -math.inf
    low_a, high_a = math.inf, -math.inf
    for k in range(first, first + count):
        a = way_angle[k]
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


@numba.njit(cache=True, nogil=True, inline='always')
def _bounds(index, m):
    """Map m's segments' and circles' rows: (first, end, first, end)."""
    return (index[m, 0], index[m, 0] + index[m, 1], index[m, 2], index[m, 2] + index[m, 3])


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
    seg, circ, vert, way_angle, vert_ways = pk.seg, pk.circ, pk.vert, pk.way_angle, \
        pk.vert_ways
    bounds = _bounds(pk.index, m)
    ax, ay = math.cos(heading), math.sin(heading)
    best = math.inf
    for k in range(bounds[0], bounds[1]):
        x0, y0 = seg[k, 0], seg[k, 1]
        d = (px - x0) * seg[k, NX] + (py - y0) * seg[k, NY]
        along = -d * (seg[k, NX] * ax + seg[k, NY] * ay)
        if along < cos_top * abs(d) - _MARGIN or abs(d) - _MARGIN > min(max_r, best):
            continue
        ex, ey = seg[k, 2] - x0, seg[k, 3] - y0
        s = ((px - x0) * ex + (py - y0) * ey) / (ex * ex + ey * ey)
        if s < 0.0 or s > 1.0 or seg[k, SOFT]:
            continue
        fx, fy = x0 + s * ex, y0 + s * ey
        r = math.hypot(fx - px, fy - py)
        if r <= 0.0 or r > max_r or r >= best:
            continue
        limit = math.radians(min(plane + slope * max(r - near, 0.0), top))
        if _within(ax, ay, fx - px, fy - py, r, math.cos(limit)) and \
                _in_sight(seg, circ, bounds, px, py, fx, fy, r):
            best = r
    for v in range(pk.index[m, 4], pk.index[m, 4] + pk.index[m, 5]):
        vx, vy = vert[v, 0] - px, vert[v, 1] - py
        if not _ahead(ax, ay, vx, vy, 0.0, min(max_r, best), cos_beam, tan2_beam):
            continue
        r = math.hypot(vx, vy)
        if r <= 0.0 or r > max_r or r >= best or vert[v, VERTEX_SOFT] or \
                not _within(ax, ay, vx, vy, r, cos_beam):
            continue
        if (r <= edge_m or _concave(way_angle, vert_ways[v, 0], vert_ways[v, 1], -vx / r,
                                    -vy / r)) and \
                _in_sight(seg, circ, bounds, px, py, vert[v, 0], vert[v, 1], r):
            best = r
    for k in range(bounds[2], bounds[3]):
        cx, cy = circ[k, 0] - px, circ[k, 1] - py
        if not _ahead(ax, ay, cx, cy, circ[k, 2], min(cyl_m, max_r, best), cos_beam,
                      tan2_beam):
            continue
        centre = math.hypot(cx, cy)
        r = centre - circ[k, 2]
        if r <= 0.0 or r > min(cyl_m, max_r) or r >= best or circ[k, CIRCLE_SOFT] or \
                not _within(ax, ay, cx, cy, centre, cos_beam):
            continue
        if _in_sight(seg, circ, bounds, px, py, px + cx * r / centre, py + cy * r / centre, r):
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
    seg, circ = pk.seg, pk.circ
    bounds = _bounds(pk.index, m)
    best = math.inf
    for k in range(bounds[0], bounds[1]):
        best = min(best, _point_segment(x, y, seg[k, 0], seg[k, 1], seg[k, 2], seg[k, 3]))
    for k in range(bounds[2], bounds[3]):
        best = min(best, math.hypot(circ[k, 0] - x, circ[k, 1] - y) - circ[k, 2])
    return best


@numba.njit(cache=True, nogil=True)
def _segments_apart(ux0, uy0, ux1, uy1, vx0, vy0, vx1, vy1):
    """fql_sim.body.segment_distances for one pair: 0 where they cross."""
    denom, t, w = _crossing(vx0 - ux0, vy0 - uy0, ux1 - ux0, uy1 - uy0, vx1 - vx0, vy1 - vy0)
    if denom != 0.0 and 0.0 <= t <= 1.0 and 0.0 <= w <= 1.0:
        return 0.0
    return min(min(_point_segment(ux0, uy0, vx0, vy0, vx1, vy1),
                   _point_segment(ux1, uy1, vx0, vy0, vx1, vy1)),
               min(_point_segment(vx0, vy0, ux0, uy0, ux1, uy1),
                   _point_segment(vx1, vy1, ux0, uy0, ux1, uy1)))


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
    seg, circ = pk.seg, pk.circ
    bounds = _bounds(pk.index, m)
    placed = False
    for k in range(bounds[0], bounds[1]):
        if x < seg[k, LOW_X] - reach - _MARGIN or x > seg[k, HIGH_X] + reach + _MARGIN \
                or y < seg[k, LOW_Y] - reach - _MARGIN or \
                y > seg[k, HIGH_Y] + reach + _MARGIN:
            continue
        x0, y0, x1, y1 = seg[k, 0], seg[k, 1], seg[k, 2], seg[k, 3]
        if _point_segment(x, y, x0, y0, x1, y1) > reach:
            continue
        if not placed:
            _place(x, y, heading, body, legs, pb, pl, edges)
            placed = True
        for i in range(pl.shape[0]):
            if _segments_apart(pl[i, 0], pl[i, 1], pl[i, 2], pl[i, 3], x0, y0, x1, y1) <= \
                    leg_radius:
                return True
        for i in range(edges.shape[0]):
            if _segments_apart(edges[i, 0], edges[i, 1], edges[i, 2], edges[i, 3], x0, y0, x1,
                               y1) == 0.0:
                return True
        if _inside(x0, y0, pb):
            return True
    for k in range(bounds[2], bounds[3]):
        cx, cy, r = circ[k, 0], circ[k, 1], circ[k, 2]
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
