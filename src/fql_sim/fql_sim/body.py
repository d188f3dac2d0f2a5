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
    walls, legs_of = scene.segments, scene.circles
    if len(walls) and (segment_distances(legs, walls) <= fp.leg_radius).any():
        return True
    if len(legs_of) and (point_distances(legs_of[:, :2], legs) <=
                         fp.leg_radius + legs_of[:, 2:3]).any():
        return True
    if len(walls) and ((segment_distances(edges, walls) == 0).any()
                       or _inside(walls[:, :2], body).any()):
        return True
    return bool(len(legs_of)) and bool(
        (_inside(legs_of[:, :2], body)
         | (point_distances(legs_of[:, :2], edges) <= legs_of[:, 2:3]).any(axis=1)).any())


def point_distances(points, segments):
    """(P, S) distances from points (P, 2) to segments (S, 4)."""
    a, e = segments[None, :, :2], segments[None, :, 2:] - segments[None, :, :2]
    rel = points[:, None, :] - a
    s = np.clip(np.sum(rel * e, axis=-1) / np.sum(e * e, axis=-1), 0.0, 1.0)
    gap = rel - s[..., None] * e
    return np.hypot(gap[..., 0], gap[..., 1])


def segment_distances(u, v):
    """(U, V) distances between segments u (U, 4) and v (V, 4): 0 where they cross."""
    p, r = u[:, None, :2], u[:, None, 2:] - u[:, None, :2]
    q, s = v[None, :, :2], v[None, :, 2:] - v[None, :, :2]
    qp = q - p
    denom = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
    with np.errstate(divide='ignore', invalid='ignore'):
        t = (qp[..., 0] * s[..., 1] - qp[..., 1] * s[..., 0]) / denom
        w = (qp[..., 0] * r[..., 1] - qp[..., 1] * r[..., 0]) / denom
    crossing = (denom != 0) & (t >= 0) & (t <= 1) & (w >= 0) & (w <= 1)
    ends = np.minimum(
        np.minimum(point_distances(u[:, :2], v), point_distances(u[:, 2:], v)),
        np.minimum(point_distances(v[:, :2], u), point_distances(v[:, 2:], u)).T)
    return np.where(crossing, 0.0, ends)


def _inside(points, polygon):
    """(P,) whether each point (P, 2) lies inside the polygon (K, 2) (even-odd rule)."""
    x, y = points[:, :1], points[:, 1:]
    x0, y0 = polygon[None, :, 0], polygon[None, :, 1]
    x1, y1 = np.roll(polygon, -1, axis=0)[None, :, 0], np.roll(polygon, -1, axis=0)[None, :, 1]
    with np.errstate(divide='ignore', invalid='ignore'):
        cross = ((y0 > y) != (y1 > y)) & (x < x0 + (y - y0) * (x1 - x0) / (y1 - y0))
    return cross.sum(axis=1) % 2 == 1
