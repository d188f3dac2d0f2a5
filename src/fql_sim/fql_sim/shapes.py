"""Obstacles as shapes, in metres: walls as segments at any angle, round legs as circles,
furniture as polygons (their edges). A ray meets them exactly: its distance, the true
normal of what it hit, and what that was (a face, a vertex, a circle), which the sonar's
physics needs: a slanted wall is one plane, not a staircase of cell faces.

Conventions: x east, y north, angles counterclockwise from +x (REP 103). A ray starts at
(x, y) and runs along (cos a, sin a) for t >= 0. A ray that meets a segment end-on, along
its line, hits its nearer end: a vertex, whose normal faces the ray. A ray through a
vertex hits that vertex. Normals always face the ray (n . d <= 0).
"""

import functools
import math
from dataclasses import dataclass

import numba
import numpy as np

FACE, VERTEX, CIRCLE = 0, 1, 2
NOTHING = -1  # the kind of a ray that hit nothing within its range
_EPS = 1e-12  # relative: hits this close to a segment's end are at its vertex


@dataclass(frozen=True)
class Shapes:
    """segments (S, 4): x0, y0, x1, y1; circles (C, 3): x, y, radius; soft_segments (S,)
    and soft_circles (C,): which are soft (fabric), sending no echo (default: none)."""

    segments: np.ndarray
    circles: np.ndarray
    soft_segments: np.ndarray = None
    soft_circles: np.ndarray = None

    def __post_init__(self):
        for name, width in (('segments', 4), ('circles', 3)):
            value = np.asarray(getattr(self, name), dtype=float).reshape(-1, width)
            if not np.isfinite(value).all():
                raise ValueError(f'{name} must be finite')
            object.__setattr__(self, name, value)
            soft = getattr(self, f'soft_{name}')
            soft = np.zeros(len(value), bool) if soft is None else np.asarray(soft, bool)
            if soft.shape != (len(value),):
                raise ValueError(f'soft_{name} must say for each of the {len(value)} {name}')
            object.__setattr__(self, f'soft_{name}', soft)
        lengths = np.hypot(self.segments[:, 2] - self.segments[:, 0],
                           self.segments[:, 3] - self.segments[:, 1])
        if (lengths <= 0).any():
            raise ValueError(f'segment {int(np.argmin(lengths))} has no length')
        if (self.circles[:, 2] <= 0).any():
            raise ValueError(f'circle {int(np.argmin(self.circles[:, 2]))} has no radius')

    @functools.cached_property
    def vertices(self):
        """(points (V, 2), [the unit directions (K, 2) of the K segments that end there]),
        each segment end once: where walls meet, or where one ends."""
        points, ways, counts, _ = self.ends
        return points, np.split(ways, np.cumsum(counts)[:-1]) if len(counts) else []

    @functools.cached_property
    def soft_vertices(self):
        """(V,) in vertices' order: a soft segment ends there. A corner's echo is two
        reflections and an edge's a diffraction off its faces: fabric on either kills it."""
        points, _, _, vertex = self.ends
        soft = np.zeros(len(points), dtype=bool)
        soft[vertex[np.repeat(self.soft_segments, 2)]] = True
        return soft

    @functools.cached_property
    def ends(self):
        """The segment ends by vertex: (points (V, 2) in the order the segments first end
        there, the unit directions (E, 2) of the segments from each vertex, vertex by
        vertex in the segments' order, how many at each vertex (V,), and the vertex of
        each end (E,), the segments' starts and ends in turn)."""
        # math.hypot, not a compiled one: the two may differ in the last bit.
        lengths = np.array([math.hypot(x1 - x0, y1 - y0)
                            for x0, y0, x1, y1 in self.segments.tolist()])
        return _ends(self.segments, lengths.reshape(-1))


_POINT = numba.types.UniTuple(numba.float64, 2)


@numba.njit(cache=True)
def _ends(seg, lengths):
    """Shapes.ends, compiled (as a Python dict it cost as much as tracing the map): a
    vertex is a point, as floats compare (-0.0 is 0.0)."""
    n = 2 * len(seg)
    ends, ways = seg.copy().reshape(n, 2), np.empty((n, 2))
    index = numba.typed.Dict.empty(_POINT, numba.int64)
    vertex = np.empty(n, dtype=np.int64)
    first = np.empty(n, dtype=np.int64)
    for e in range(n):
        k, other = e // 2, 2 * (1 - e % 2)  # the segment, and where its other end is
        ways[e, 0] = (seg[k, other] - ends[e, 0]) / lengths[k]
        ways[e, 1] = (seg[k, other + 1] - ends[e, 1]) / lengths[k]
        key = (ends[e, 0] + 0.0, ends[e, 1] + 0.0)  # numba's dict tells -0.0 from 0.0
        if key not in index:
            first[len(index)] = e
            index[key] = len(index)
        vertex[e] = index[key]
    v = len(index)
    counts = np.zeros(v, dtype=np.int64)
    for e in range(n):
        counts[vertex[e]] += 1
    at = np.cumsum(counts) - counts
    grouped = np.empty((n, 2))
    for e in range(n):  # each vertex's ways in the segments' order
        grouped[at[vertex[e]]] = ways[e]
        at[vertex[e]] += 1
    return ends[first[:v]], grouped, counts, vertex


def shapes(segments=(), circles=(), polygons=(), soft_polygons=()):
    """Shapes of loose segments, circles and closed polygons ((K, 2) corner arrays);
    soft_polygons are closed polygons of fabric (a sofa): they send no echo."""
    edges = [np.asarray(segments, dtype=float).reshape(-1, 4)]
    soft = [np.zeros(len(edges[0]), bool)]
    for fabric, group in ((False, polygons), (True, soft_polygons)):
        for corners in group:
            corners = np.asarray(corners, dtype=float).reshape(-1, 2)
            if len(corners) < 3:
                raise ValueError(f'a polygon needs 3 corners, got {len(corners)}')
            edges.append(np.hstack([corners, np.roll(corners, -1, axis=0)]))
            soft.append(np.full(len(corners), fabric))
    return Shapes(np.vstack(edges), np.asarray(circles, dtype=float).reshape(-1, 3),
                  np.concatenate(soft))


def cast(scene, x, y, angle, max_m=np.inf):
    """Rays from (x, y) along angle (radians), broadcast to shape (R,): (distance (R,),
    normal (R, 2), kind (R,) FACE / VERTEX / CIRCLE, index (R,) of the segment or the
    circle). Past max_m: inf, NOTHING, index -1. A ray from inside a circle hits it at 0."""
    x, y, angle = (a.ravel() for a in np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (x, y, angle))))
    d = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    best = np.full(len(x), np.inf)
    normal = np.zeros((len(x), 2))
    kind = np.full(len(x), NOTHING, dtype=np.int8)
    index = np.full(len(x), -1, dtype=np.int64)
    for hits in (_segment_hits(scene.segments, x, y, d), _circle_hits(scene.circles, x, y, d)):
        t, n, k, i = hits
        nearer = t < best
        best[nearer], normal[nearer], kind[nearer], index[nearer] = (
            t[nearer], n[nearer], k[nearer], i[nearer])
    far = best > max_m
    best[far], normal[far], kind[far], index[far] = np.inf, 0.0, NOTHING, -1
    return best, normal, kind, index


def _first(t):
    """(t, shape) of the nearest hit per ray, from t (R, S): the lowest index wins a tie,
    within rounding (two edges meeting at a vertex give it in other last bits)."""
    nearest = t.min(axis=1)
    i = np.argmax(t <= (nearest + _EPS * np.maximum(nearest, 1.0))[:, None], axis=1)
    return nearest, i


def _missed(r):
    return np.full(r, np.inf), np.zeros((r, 2)), np.full(r, NOTHING, dtype=np.int8), \
        np.full(r, -1)


def _segment_hits(seg, x, y, d):
    if not len(seg):
        return _missed(len(x))
    a, e = seg[None, :, :2], seg[None, :, 2:] - seg[None, :, :2]  # start, extent (1, S, 2)
    p = np.stack([x, y], axis=1)[:, None, :]  # (R, 1, 2)
    dd = d[:, None, :]
    ap = a - p
    denom = _cross(dd, e)  # (R, S): 0 when parallel
    with np.errstate(divide='ignore', invalid='ignore'):
        t = _cross(ap, e) / denom
        s = _cross(ap, dd) / denom
    crossing = (denom != 0) & (t >= 0) & (s >= -_EPS) & (s <= 1 + _EPS)
    t_cross = np.where(crossing, t, np.inf)
    # Along the segment's line: its nearer end ahead of the ray.
    collinear = (denom == 0) & (np.abs(_cross(ap, dd)) <= _EPS * np.hypot(*np.moveaxis(e, -1, 0)))
    ends = np.stack([_dot(ap, dd), _dot(ap + e, dd)], axis=-1)  # (R, S, 2) along the ray
    ends = np.where(ends >= 0, ends, np.inf)
    t_along = np.where(collinear, ends.min(axis=-1), np.inf)
    t_all = np.minimum(t_cross, t_along)
    t_hit, i = _first(t_all)
    rows = np.arange(len(x))
    hit = np.isfinite(t_hit)
    s_hit = np.where(crossing[rows, i], s[rows, i], 0.0)
    vertex = hit & ((s_hit <= _EPS) | (s_hit >= 1 - _EPS) | ~crossing[rows, i])
    ext = seg[i, 2:] - seg[i, :2]
    n = np.stack([-ext[:, 1], ext[:, 0]], axis=1) / np.hypot(ext[:, 0], ext[:, 1])[:, None]
    n = np.where((_dot(n, d) > 0)[:, None], -n, n)
    n = np.where((vertex & ~crossing[rows, i])[:, None], -d, n)  # end-on: face the ray
    kind = np.where(vertex, VERTEX, FACE).astype(np.int8)
    return t_hit, n, kind, np.where(hit, i, -1)


def _circle_hits(circles, x, y, d):
    if not len(circles):
        return _missed(len(x))
    c, r = circles[None, :, :2], circles[None, :, 2]
    p = np.stack([x, y], axis=1)[:, None, :]
    f = p - c
    b = _dot(f, d[:, None, :])
    q = _dot(f, f) - r * r
    disc = b * b - q
    with np.errstate(invalid='ignore'):
        root = np.sqrt(disc)
    t = np.where(q <= 0, 0.0, -b - root)  # inside: at once
    t = np.where((disc >= 0) & (t >= 0), t, np.inf)
    t_hit, i = _first(t)
    hit = np.isfinite(t_hit)
    radial = np.stack([x, y], axis=1) + np.where(hit, t_hit, 0.0)[:, None] * d - circles[i, :2]
    norm = np.hypot(radial[:, 0], radial[:, 1])
    n = np.where((hit & (norm > 0))[:, None], radial / np.where(norm > 0, norm, 1.0)[:, None], -d)
    return t_hit, n, np.full(len(x), CIRCLE, dtype=np.int8), np.where(hit, i, -1)


def _cross(u, v):
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _dot(u, v):
    return u[..., 0] * v[..., 0] + u[..., 1] * v[..., 1]
