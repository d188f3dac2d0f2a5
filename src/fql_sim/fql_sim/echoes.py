"""What an HC-SR04 hears among shapes (fql_sim.shapes), per kind of target, as physics
and the published measurements have it. A ping's range is that of the nearest echo
heard, or none (inf).

- Planes reflect specularly: the only echo is the one along the wall's normal, so a wall
  is heard at its perpendicular distance when the foot of that perpendicular lies on the
  wall, nothing hides it, and the sensor's axis is within the plane limit of it (Kuc and
  Siegel, IEEE PAMI 9(6), 1987). The limit: about 20 degrees near 60 cm, rising about
  0.15 degrees/cm, level at about 23.5 degrees beyond (G. Dyrkacz, "HC-SR04 beam tests",
  github.com/GaryDyr/HC-SR04-beam-tests: a large flat panel swept in front of the sensor).
- Concave corners (a room's) retro-reflect as strongly as a plane (Barshan and Kuc, IEEE
  PAMI 12(6), 1990): heard anywhere in the beam, out to the sensor's range.
- Convex edges (a box's corner, a wall's free end) only diffract and are the hardest
  targets (Kuc, IEEE PAMI 1990): heard in the beam, and only near (edge_m).
- Cylinders (legs) face the sensor from every side but echo weakly: heard in the beam
  out to cylinder_m. Dyrkacz: a 2.5 cm yardstick last read reliably at 2.15 m and lost at
  about 2.45 m; Parallax's PING))) guide: an 8.9 cm cylinder heard at 20 degrees off axis
  out to 1.66 m, and not at all by 2.29 m.
- The beam, for everything but planes: half-width beam_deg (Parallax: 20-25 degrees for
  the cylinder; the datasheet's 15 degree "effectual angle" is a full width).

Numbers no measurement pins down (edge_m, cylinder_m, the beam, the plane limit's
spread) are the ranges of the box that training draws from and evaluation judges at its
corners; EchoModel's defaults are the nominal values.
"""

import math
from dataclasses import dataclass

import numpy as np

from fql_sim.shapes import NOTHING, cast

NONE, PLANE, CORNER, EDGE, CYLINDER = 0, 1, 2, 3, 4
_SEEN = 1e-6  # m: a target is in sight when the ray to it stops this close to it


@dataclass(frozen=True)
class EchoModel:
    plane_deg: float = 20.0  # the plane limit out to plane_near_m (Dyrkacz)
    plane_near_m: float = 0.6
    plane_slope_deg_per_m: float = 15.0  # 0.15 degrees/cm (0.10-0.22) beyond it
    plane_max_deg: float = 23.5  # where it levels
    beam_deg: float = 20.0  # half-width for corners, edges and cylinders
    edge_m: float = 0.5  # convex edges heard out to this
    cylinder_m: float = 2.3  # cylinders heard out to this
    max_range_m: float = 4.0  # the sensor's range (datasheet)

    def plane_limit_deg(self, r):
        """The plane limit at range r m."""
        rise = self.plane_slope_deg_per_m * max(r - self.plane_near_m, 0.0)
        return min(self.plane_deg + rise, self.plane_max_deg)


def echo(scene, model, x, y, heading):
    """(range m, kind) of what a sensor at (x, y) facing heading (radians) hears: the
    nearest echo of a plane, a corner, an edge or a cylinder; (inf, NONE) for silence."""
    axis = np.array([math.cos(heading), math.sin(heading)])
    heard = [(math.inf, NONE)]
    heard += _planes(scene, model, x, y, axis)
    heard += _vertices(scene, model, x, y, axis)
    heard += _cylinders(scene, model, x, y, axis)
    return min(heard)


def _off_axis_deg(axis, v):
    return math.degrees(math.acos(max(-1.0, min(1.0, float(axis @ v) / float(np.hypot(*v))))))


def _in_sight(scene, x, y, target, r):
    """Whether the ray from (x, y) to target (r m away) meets nothing before it."""
    t, _, kind, _ = cast(scene, x, y, math.atan2(target[1] - y, target[0] - x))
    return kind[0] != NOTHING and t[0] >= r - _SEEN


def _planes(scene, model, x, y, axis):
    p = np.array([x, y])
    for x0, y0, x1, y1 in scene.segments:
        a, e = np.array([x0, y0]), np.array([x1 - x0, y1 - y0])
        s = float((p - a) @ e / (e @ e))
        if not 0.0 <= s <= 1.0:
            continue  # the normal path misses the wall: only its ends may echo
        foot = a + s * e
        r = float(np.hypot(*(foot - p)))
        if 0 < r <= model.max_range_m and \
                _off_axis_deg(axis, foot - p) <= model.plane_limit_deg(r) and \
                _in_sight(scene, x, y, foot, r):
            yield r, PLANE


def _vertices(scene, model, x, y, axis):
    p = np.array([x, y])
    for vertex, ways in corners(scene).items():
        v = np.array(vertex)
        r = float(np.hypot(*(v - p)))
        concave = _concave(ways, (p - v) / r) if r > 0 else False
        reach = model.max_range_m if concave else model.edge_m
        if 0 < r <= reach and _off_axis_deg(axis, v - p) <= model.beam_deg and \
                _in_sight(scene, x, y, v, r):
            yield r, CORNER if concave else EDGE


def _cylinders(scene, model, x, y, axis):
    p = np.array([x, y])
    for cx, cy, radius in scene.circles:
        to = np.array([cx, cy]) - p
        centre = float(np.hypot(*to))
        r = centre - radius
        if 0 < r <= min(model.cylinder_m, model.max_range_m) and \
                _off_axis_deg(axis, to) <= model.beam_deg and \
                _in_sight(scene, x, y, p + to * (r / centre), r):
            yield r, CYLINDER


def corners(scene):
    """{vertex (x, y): the unit directions (K, 2) of the segments that end there}."""
    ways = {}
    for x0, y0, x1, y1 in scene.segments:
        length = math.hypot(x1 - x0, y1 - y0)
        for (vx, vy), (ux, uy) in (((x0, y0), (x1, y1)), ((x1, y1), (x0, y0))):
            ways.setdefault((vx, vy), []).append(((ux - vx) / length, (uy - vy) / length))
    return {v: np.array(w) for v, w in ways.items()}


def _concave(ways, towards):
    """Whether the sector between the walls that holds `towards` (the unit direction to
    the sensor) is under 180 degrees: the sensor looks into a corner, not at an edge."""
    angles = np.sort(np.arctan2(ways[:, 1], ways[:, 0]))
    look = math.atan2(towards[1], towards[0])
    after = angles[angles > look]
    before = angles[angles <= look]
    upper = after[0] if len(after) else angles[0] + 2 * math.pi
    lower = before[-1] if len(before) else angles[-1] - 2 * math.pi
    return len(angles) > 1 and upper - lower < math.pi - 1e-9
