"""The CR-6's footprint as built, from its calibration (cr6_driver.kinematics): the body
(the hexagon of the six coxa mounts) and each leg, a capsule from its mount to where
its foot stands. A contact is any part of it touching an obstacle (fql_sim.shapes): the
legs reach 0.20-0.22 m from the centre, where the paper's particle or a 10 cm disc
would slip past a chair leg."""

import math
from dataclasses import dataclass

import numpy as np

from cr6_driver.kinematics import neutral_foot

# The legs' thickness is not in the calibration: servo horns and tubes of about 2 cm,
# an estimate (a range, 1-3 cm, for the model's box).
LEG_RADIUS_M = 0.01


@dataclass(frozen=True)
class Footprint:
    """In the body frame (x forward, y left, metres): body (6, 2) the mounts, in order
    around the body; legs (6, 4) mount x, y, foot x, y; leg_radius."""

    body: np.ndarray
    legs: np.ndarray
    leg_radius: float = LEG_RADIUS_M

    @property
    def reach_m(self):
        """How far from the centre any part reaches."""
        ends = self.legs.reshape(-1, 2)
        return float(np.hypot(ends[:, 0], ends[:, 1]).max()) + self.leg_radius


def footprint(cal, leg_radius=LEG_RADIUS_M):
    """The Footprint of a cr6_driver Calibration, its feet where they stand."""
    legs = np.array([(leg.x, leg.y, *neutral_foot(cal, leg)[:2]) for leg in cal.legs])
    order = np.argsort(np.arctan2(legs[:, 1], legs[:, 0]))
    return Footprint(legs[order, :2], legs, leg_radius)


def placed(fp, x, y, heading):
    """(body (6, 2), legs (6, 4)) of the footprint at the pose, in the world frame."""
    c, s = math.cos(heading), math.sin(heading)
    turn = np.array([[c, -s], [s, c]])
    body = fp.body @ turn.T + (x, y)
    legs = (fp.legs.reshape(-1, 2) @ turn.T + (x, y)).reshape(-1, 4)
    return body, legs


def touches(fp, scene, x, y, heading):
    """Whether the robot at the pose touches any shape of the scene."""
    body, legs = placed(fp, x, y, heading)
    edges = np.hstack([body, np.roll(body, -1, axis=0)])
    for a in legs:
        if any(_segments_apart(a, b) <= fp.leg_radius for b in scene.segments):
            return True
        if any(_point_to_segment(c[:2], a) <= fp.leg_radius + c[2] for c in scene.circles):
            return True
    for b in scene.segments:
        if any(_segments_apart(e, b) == 0.0 for e in edges) or _inside(b[:2], body):
            return True
    return any(_inside(c[:2], body) or min(_point_to_segment(c[:2], e) for e in edges) <= c[2]
               for c in scene.circles)


def _point_to_segment(p, seg):
    a, b = np.asarray(seg[:2]), np.asarray(seg[2:])
    e = b - a
    s = np.clip((p - a) @ e / (e @ e), 0.0, 1.0)
    return float(np.hypot(*(p - (a + s * e))))


def _segments_apart(u, v):
    """The distance between two segments (x0, y0, x1, y1): 0 where they cross."""
    p, r = np.asarray(u[:2]), np.asarray(u[2:]) - np.asarray(u[:2])
    q, s = np.asarray(v[:2]), np.asarray(v[2:]) - np.asarray(v[:2])
    denom = r[0] * s[1] - r[1] * s[0]
    if denom != 0.0:
        t = ((q - p)[0] * s[1] - (q - p)[1] * s[0]) / denom
        w = ((q - p)[0] * r[1] - (q - p)[1] * r[0]) / denom
        if 0.0 <= t <= 1.0 and 0.0 <= w <= 1.0:
            return 0.0
    return min(_point_to_segment(np.asarray(u[:2]), v), _point_to_segment(np.asarray(u[2:]), v),
               _point_to_segment(np.asarray(v[:2]), u), _point_to_segment(np.asarray(v[2:]), u))


def _inside(p, polygon):
    """Whether p lies inside the polygon (K, 2) (even-odd rule)."""
    x, y = p
    inside = False
    for (x0, y0), (x1, y1) in zip(polygon, np.roll(polygon, -1, axis=0), strict=True):
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside
