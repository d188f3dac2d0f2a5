"""RViz markers of the sim: the robot, its three sonar cones at their readings coloured
by the winning fuzzy set, and its recent path, all in the map frame (no TF needed); in
the shape world, the CR-6's footprint too, and the cones from its sonar mounts."""

import math

import numpy as np
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from fql_sim.body import placed
from fql_sonar.fuzzy import FAR, MIDDLE, NEAR
from fql_sonar.ranges import winning_sets

SET_COLOURS = {NEAR: (0.9, 0.1, 0.1), MIDDLE: (0.95, 0.75, 0.1), FAR: (0.1, 0.7, 0.2)}
CONE_STEPS = 6  # triangles across a cone


def sim_markers(stamp, frame_id, pose, ranges, config, path, robot=None, cone_deg=None):
    """pose (x, y, heading); ranges (3,) metres; path [(x, y), ...]. robot: the shape
    world's (fql_sim.shape_world.Robot): the cones from its sonar mounts, and its
    footprint drawn; else from the centre at config's sonar angles. cone_deg: the cones'
    width (default config's cone_deg)."""
    x, y, heading = pose
    c, s = math.cos(heading), math.sin(heading)
    mounts = robot.mounts if robot is not None else [
        (0.0, 0.0, a) for a in config.sonar_angles_deg]
    out = MarkerArray()
    arrow = _marker(stamp, frame_id, 'robot', 0, Marker.ARROW, (0.2, 0.4, 1.0))
    arrow.pose.position.x, arrow.pose.position.y = x, y
    arrow.pose.orientation.z = math.sin(heading / 2)
    arrow.pose.orientation.w = math.cos(heading / 2)
    arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.12, 0.04, 0.04
    out.markers.append(arrow)
    half = math.radians(max(config.cone_deg if cone_deg is None else cone_deg, 1.0)) / 2
    winners = winning_sets(ranges, config.min_range_m, config.max_range_m)
    for k, ((mx, my, offset), r) in enumerate(zip(mounts, ranges, strict=True)):
        ox, oy = x + c * mx - s * my, y + s * mx + c * my
        colour = SET_COLOURS[int(winners[k])]
        cone = _marker(stamp, frame_id, 'sonar', k, Marker.TRIANGLE_LIST, colour,
                       alpha=0.25 if math.isinf(r) else 0.6)
        length = min(max(r, 0.0), config.max_range_m)
        a = heading + math.radians(offset)
        edges = np.linspace(a - half, a + half, CONE_STEPS + 1)
        for a0, a1 in zip(edges[:-1], edges[1:], strict=True):
            cone.points += [Point(x=ox, y=oy),
                            Point(x=ox + length * math.cos(a0), y=oy + length * math.sin(a0)),
                            Point(x=ox + length * math.cos(a1), y=oy + length * math.sin(a1))]
        cone.pose.orientation.w = 1.0
        cone.scale.x = cone.scale.y = cone.scale.z = 1.0
        out.markers.append(cone)
    if robot is not None:
        out.markers.append(_footprint(stamp, frame_id, robot.footprint, x, y, heading))
    trail = _marker(stamp, frame_id, 'path', 0, Marker.LINE_STRIP, (0.2, 0.4, 1.0))
    trail.points = [Point(x=float(px), y=float(py)) for px, py in path]
    trail.pose.orientation.w = 1.0
    trail.scale.x = 0.01
    out.markers.append(trail)
    return out


def _footprint(stamp, frame_id, fp, x, y, heading):
    """The body's outline and each leg, mount to foot, as line segments."""
    body, legs = placed(fp, x, y, heading)
    lines = _marker(stamp, frame_id, 'footprint', 0, Marker.LINE_LIST, (0.9, 0.6, 0.1))
    edges = np.hstack([body, np.roll(body, -1, axis=0)])
    for x0, y0, x1, y1 in np.vstack([edges, legs]).tolist():
        lines.points += [Point(x=x0, y=y0), Point(x=x1, y=y1)]
    lines.pose.orientation.w = 1.0
    lines.scale.x = 2 * fp.leg_radius
    return lines


def _marker(stamp, frame_id, ns, marker_id, kind, rgb, alpha=0.9):
    m = Marker()
    m.header.stamp = stamp
    m.header.frame_id = frame_id
    m.ns, m.id, m.type, m.action = ns, marker_id, kind, Marker.ADD
    m.color = ColorRGBA(r=rgb[0], g=rgb[1], b=rgb[2], a=alpha)
    return m
