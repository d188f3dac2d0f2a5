"""A shape world's room in 3-D, for the physics (fql_sim.physics) and its sonar
(fql_sim.sonar3d): the walls stand 1 m high; four legs at the corners of a rectangle
carry a top at a table's height (72-76 cm) or, for a chair's 40-60 cm square, a seat at a
chair's (43-48 cm); a lone circle is a post from floor to 1 m; and low obstacles lie on the
floor under the sonars' beam: 4 cm threshold strips and 12 mm cables.

A sonar 10 cm above the floor may pass under a top or a seat, and hears their fronts only
as the edges they are. The physics counts a contact against a wall, a leg, a post, a top
or a seat; a low obstacle is walked on, not touched: it only trips.
"""

import math
from dataclasses import dataclass

import numpy as np

from fql_sim.body import point_distances

WALL_HEIGHT_M = 1.0
WALL_THICKNESS_M = 0.004  # the 2-D walls are lines: a thin box, 2 mm either side
SLAB_M = 0.03  # a top's or a seat's thickness
TABLE_TOP_M = (0.72, 0.76)
SEAT_M = (0.43, 0.48)
CHAIR_SIDE_M = 0.7  # legs at most this far apart carry a seat, further a table's top
THRESHOLD = ((0.6, 0.9), 0.05, 0.04)  # length range, width, height (m)
CABLE = ((1.0, 2.0), 0.012, 0.012)
LOW_CLEAR_M = 0.05  # a low obstacle lies this far from any shape at least
PLACE_TRIES = 100
SCENE_GROUP, LOW_GROUP = 2, 3  # MJCF geom groups: contacts count the first only
_SAME = 1e-6  # m: leg centres on one line


@dataclass(frozen=True)
class Scene:
    """shapes: the plan (fql_sim.shapes.Shapes); heights (C,): each circle's top; boxes
    (B, 7) and low (L, 7): cx, cy, cz, half x, half y, half z, yaw of the tops and seats,
    and of the low obstacles."""

    shapes: object
    heights: np.ndarray
    boxes: np.ndarray
    low: np.ndarray

    def xml(self):
        """MJCF worldbody geoms: walls as thin boxes, circles as cylinders, boxes."""
        geoms = []
        for k, (x0, y0, x1, y1) in enumerate(self.shapes.segments):
            length, yaw = math.hypot(x1 - x0, y1 - y0), math.atan2(y1 - y0, x1 - x0)
            geoms.append(_box(f'wall{k}', ((x0 + x1) / 2, (y0 + y1) / 2, WALL_HEIGHT_M / 2),
                              (length / 2, WALL_THICKNESS_M / 2, WALL_HEIGHT_M / 2), yaw,
                              SCENE_GROUP))
        for k, ((x, y, r), h) in enumerate(zip(self.shapes.circles, self.heights, strict=True)):
            geoms.append(f'    <geom name="leg{k}" type="cylinder" pos="{x:.6f} {y:.6f} '
                         f'{h / 2:.6f}" size="{r:.6f} {h / 2:.6f}" group="{SCENE_GROUP}"/>')
        for name, rows, group in (('top', self.boxes, SCENE_GROUP), ('low', self.low, LOW_GROUP)):
            for k, (cx, cy, cz, hx, hy, hz, yaw) in enumerate(rows):
                geoms.append(_box(f'{name}{k}', (cx, cy, cz), (hx, hy, hz), yaw, group))
        return '\n'.join(geoms)


def _box(name, centre, half, yaw, group):
    return (f'    <geom name="{name}" type="box" pos="{centre[0]:.6f} {centre[1]:.6f} '
            f'{centre[2]:.6f}" euler="0 0 {yaw:.6f}" size="{half[0]:.6f} {half[1]:.6f} '
            f'{half[2]:.6f}" group="{group}"/>')


def furnish(shapes, rng, free=(), low=0, clear_of=None):
    """The Scene of a plan: tops and seats on its furniture's legs, heights drawn from
    rng; and `low` low obstacles (thresholds and cables by turns) at points drawn from
    free (K, 2), each LOW_CLEAR_M clear of every shape and clear_of ((x, y), radius m):
    where the robot stands."""
    circles = shapes.circles
    heights = np.full(len(circles), WALL_HEIGHT_M)
    boxes = []
    for legs, (x0, y0, x1, y1) in furniture(circles):
        chair = max(x1 - x0, y1 - y0) <= CHAIR_SIDE_M
        top = float(rng.uniform(*(SEAT_M if chair else TABLE_TOP_M)))
        heights[legs] = top - SLAB_M
        r = circles[legs, 2].max()
        boxes.append(((x0 + x1) / 2, (y0 + y1) / 2, top - SLAB_M / 2,
                      (x1 - x0) / 2 + r, (y1 - y0) / 2 + r, SLAB_M / 2, 0.0))
    lows = [_low(shapes, rng, np.asarray(free, dtype=float).reshape(-1, 2),
                 CABLE if k % 2 else THRESHOLD, clear_of) for k in range(low)]
    return Scene(shapes, heights, np.array(boxes, dtype=float).reshape(-1, 7),
                 np.array([w for w in lows if w is not None], dtype=float).reshape(-1, 7))


def furniture(circles):
    """[(the 4 circles' indices, (x0, y0, x1, y1) of their centres)]: circles at the
    corners of an axis-aligned rectangle, each in one at most, the smallest first."""
    xy = circles[:, :2]
    n = len(xy)
    rects = []
    for a in range(n):
        for b in range(n):
            if abs(xy[b, 1] - xy[a, 1]) > _SAME or xy[b, 0] <= xy[a, 0]:
                continue
            for c in range(n):
                if abs(xy[c, 0] - xy[a, 0]) > _SAME or xy[c, 1] <= xy[a, 1]:
                    continue
                d = np.nonzero(np.abs(xy - (xy[b, 0], xy[c, 1])).max(axis=1) <= _SAME)[0]
                if len(d):
                    area = (xy[b, 0] - xy[a, 0]) * (xy[c, 1] - xy[a, 1])
                    rects.append((area, (a, b, c, int(d[0]))))
    used, out = set(), []
    for _, legs in sorted(rects):
        if used.isdisjoint(legs):
            used.update(legs)
            x0, y0 = xy[legs[0]]
            out.append((np.array(legs), (x0, y0, xy[legs[1], 0], xy[legs[2], 1])))
    return out


def _low(shapes, rng, free, kind, clear_of):
    """One low obstacle's box row, or None where no place of PLACE_TRIES is clear."""
    (shortest, longest), width, height = kind
    for _ in range(PLACE_TRIES if len(free) else 0):
        centre = free[rng.integers(len(free))]
        length, yaw = rng.uniform(shortest, longest), rng.uniform(0.0, math.pi)
        along = np.linspace(-length / 2, length / 2, 9)[:, None] * (math.cos(yaw), math.sin(yaw))
        points = centre + along
        if clearance(shapes, points).min() < LOW_CLEAR_M + width / 2:
            continue
        if clear_of is not None and \
                np.hypot(*(points - clear_of[0]).T).min() < clear_of[1] + width / 2:
            continue
        return (*centre, height / 2, length / 2, width / 2, height / 2, yaw)
    return None


def clearance(shapes, points):
    """Each point's (N, 2) distance to the nearest segment or circle of the plan."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    best = np.full(len(points), np.inf)
    if len(shapes.segments):
        best = point_distances(points, shapes.segments).min(axis=1)
    c = shapes.circles
    if len(c):
        best = np.minimum(best, (np.linalg.norm(points[:, None] - c[None, :, :2], axis=-1)
                                 - c[None, :, 2]).min(axis=1))
    return best
