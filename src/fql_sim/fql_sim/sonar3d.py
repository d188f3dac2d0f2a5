"""What an HC-SR04 hears in a 3-D room (fql_sim.scene) on the physics: the sonar physics
of fql_sim.echoes per kind of target (its sources are there), with the angles taken in
3-D from the sonar's axis as the body carries it (pitched and rolled too), and sight
checked by MuJoCo's rays through the scene as it stands (mj_ray), so that a top hides
what lies behind it at its height and a seat lets the beam pass under it.

- Planes: a face is heard at its perpendicular distance when the foot of that
  perpendicular lies on it and within the plane limit of the axis: the walls, and the
  sides, tops and undersides of boxes (a top's underside, straight above the sonar, never).
  The floor is such a plane too, and is never heard by a sonar that looks along it.
- Edges: a wall's vertical end or corner, where the 2-D walls meet (concave: heard out to
  the sensor's range; convex: to edge_m), and every edge of a box (convex), each at its
  nearest point, within the beam.
- Cylinders: at the nearest point of their side, within the beam, out to cylinder_m.
- Soft shapes (fql_sim.shapes) send nothing, and hide what lies behind them.

A ray fan would find a plane's echo only where one of its rays lies along the normal;
taking each target's echo point exactly and then casting one ray to it finds it always.
"""

import math

import mujoco
import numpy as np

from fql_sim.echoes import CORNER, CYLINDER, EDGE, NONE, PLANE, is_concave, within
from fql_sim.scene import LOW_GROUP, SCENE_GROUP, WALL_HEIGHT_M, WALL_THICKNESS_M

SIGHT_M = WALL_THICKNESS_M + 0.001  # a ray stopping this short of a target still sees it:
# the walls' boxes stand half their thickness in front of the lines their echoes come from


class Sonar3d:
    """Echoes in a Scene standing in a MuJoCo model (its geoms in SCENE_GROUP and
    LOW_GROUP); echo_model: fql_sim.echoes.EchoModel."""

    def __init__(self, scene, model, data, echo_model):
        self.model, self.data, self.echo_model = model, data, echo_model
        self.groups = np.zeros(6, dtype=np.uint8)
        self.groups[[SCENE_GROUP, LOW_GROUP]] = 1
        self.geom = np.zeros(1, dtype=np.int32)
        planes, edges = [_walls(scene.shapes)], [np.zeros((0, 2, 3))]
        for box in np.vstack([scene.boxes, scene.low]):
            faces, box_edges = _box(box)
            planes.append(faces)
            edges.append(box_edges)
        self.planes = np.vstack(planes)  # (P, 5, 3): centre, normal, u, v, (hu, hv, 0)
        self.edges = np.vstack(edges)  # (E, 2, 3): ends
        points, ways = scene.shapes.vertices
        hard = ~scene.shapes.soft_vertices  # soft shapes hide, and send nothing
        self.vertices, self.ways = points[hard], [w for w, h in zip(ways, hard, strict=True) if h]
        c = np.column_stack([scene.shapes.circles, scene.heights])
        self.cylinders = c[~scene.shapes.soft_circles].reshape(-1, 4)

    def echo(self, p, axis):
        """(range m, kind) heard by a sonar at p (3,) along the unit axis (3,)."""
        p, axis = np.asarray(p, dtype=float), np.asarray(axis, dtype=float)
        found = [self._planes(p, axis), self._vertical_edges(p, axis),
                 self._box_edges(p, axis), self._cylinders(p, axis)]
        r = np.concatenate([f[0] for f in found])
        kinds = np.concatenate([f[1] for f in found])
        points = np.concatenate([f[2] for f in found])
        for k in np.argsort(r, kind='stable'):
            if self._in_sight(p, points[k], r[k]):
                return float(r[k]), int(kinds[k])
        return math.inf, NONE

    def _in_sight(self, p, target, r):
        vec = (target - p) / r
        dist = mujoco.mj_ray(self.model, self.data, p, vec, self.groups, 1, -1, self.geom)
        return dist < 0 or dist >= r - SIGHT_M  # none: the target's own edge, grazed

    def _planes(self, p, axis):
        c, n, u, v, half = np.moveaxis(self.planes, 1, 0)
        d = ((p - c) * n).sum(axis=1)
        foot = p - d[:, None] * n
        off = foot - c
        on = (np.abs((off * u).sum(1)) <= half[:, 0]) & (np.abs((off * v).sum(1)) <= half[:, 1])
        r = np.abs(d)
        m = self.echo_model
        keep = on & (r > 0) & (r <= m.max_range_m) & within(axis, foot - p,
                                                           m.plane_limit_deg(r))
        return r[keep], np.full(int(keep.sum()), PLANE), foot[keep]

    def _vertical_edges(self, p, axis):
        """The 2-D walls' ends, standing WALL_HEIGHT_M: concave or convex as seen from p."""
        m = self.echo_model
        points = np.column_stack([self.vertices, np.full(len(self.vertices),
                                                         min(max(p[2], 0.0), WALL_HEIGHT_M))])
        r = np.linalg.norm(points - p, axis=1)
        seen = (r > 0) & (r <= m.max_range_m) & within(axis, points - p, m.beam_deg)
        kind = np.full(len(r), EDGE)
        for k in np.nonzero(seen)[0]:
            flat = p[:2] - points[k, :2]
            norm = math.hypot(*flat)
            if norm > 0 and is_concave(self.ways[k], flat / norm):
                kind[k] = CORNER
        keep = seen & ((kind == CORNER) | (r <= m.edge_m))
        return r[keep], kind[keep], points[keep]

    def _box_edges(self, p, axis):
        a, b = self.edges[:, 0], self.edges[:, 1]
        e = b - a
        s = np.clip(((p - a) * e).sum(1) / (e * e).sum(1), 0.0, 1.0)
        near = a + s[:, None] * e
        r = np.linalg.norm(near - p, axis=1)
        m = self.echo_model
        keep = (r > 0) & (r <= m.edge_m) & within(axis, near - p, m.beam_deg)
        return r[keep], np.full(int(keep.sum()), EDGE), near[keep]

    def _cylinders(self, p, axis):
        x, y, radius, top = self.cylinders.T
        flat = p[:2] - np.column_stack([x, y])
        centre = np.hypot(*flat.T)
        out = flat / np.where(centre > 0, centre, 1.0)[:, None]
        near = np.column_stack([np.column_stack([x, y]) + radius[:, None] * out,
                                np.clip(p[2], 0.0, top)])
        r = np.linalg.norm(near - p, axis=1)
        m = self.echo_model
        keep = (centre > radius) & (r <= min(m.cylinder_m, m.max_range_m)) & \
            within(axis, near - p, m.beam_deg)
        return r[keep], np.full(int(keep.sum()), CYLINDER), near[keep]


def _walls(shapes):
    """Each hard 2-D wall as an upright face from the floor to WALL_HEIGHT_M."""
    seg = shapes.segments[~shapes.soft_segments]
    if not len(seg):
        return np.zeros((0, 5, 3))
    e = seg[:, 2:] - seg[:, :2]
    length = np.hypot(e[:, 0], e[:, 1])
    u = np.column_stack([e / length[:, None], np.zeros(len(seg))])
    up = np.tile((0.0, 0.0, 1.0), (len(seg), 1))
    centre = np.column_stack([(seg[:, :2] + seg[:, 2:]) / 2, np.full(len(seg),
                                                                      WALL_HEIGHT_M / 2)])
    half = np.column_stack([length / 2, np.full(len(seg), WALL_HEIGHT_M / 2),
                            np.zeros(len(seg))])
    return np.stack([centre, np.cross(up, u), u, up, half], axis=1)


def _box(row):
    """(faces (6, 5, 3), edges (12, 2, 3)) of a box row: cx, cy, cz, hx, hy, hz, yaw."""
    cx, cy, cz, hx, hy, hz, yaw = row
    c, s = math.cos(yaw), math.sin(yaw)
    axes = np.array([(c, s, 0.0), (-s, c, 0.0), (0.0, 0.0, 1.0)])
    half = np.array([hx, hy, hz])
    centre = np.array([cx, cy, cz])
    faces, edges = [], []
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        for sign in (-1.0, 1.0):
            faces.append((centre + sign * half[i] * axes[i], sign * axes[i], axes[j], axes[k],
                          (half[j], half[k], 0.0)))
            for other in (-1.0, 1.0):
                mid = centre + sign * half[j] * axes[j] + other * half[k] * axes[k]
                edges.append((mid - half[i] * axes[i], mid + half[i] * axes[i]))
    return np.array(faces, dtype=float), np.array(edges, dtype=float)
