"""RViz markers of the sim: the robot, its three sonar cones at their readings coloured
by the winning fuzzy set, and its recent path, all in the map frame (no TF needed)."""

import math

import numpy as np
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from fql_sonar.fuzzy import FAR, MIDDLE, NEAR
from fql_sonar.ranges import winning_sets

SET_COLOURS = {NEAR: (0.9, 0.1, 0.1), MIDDLE: (0.95, 0.75, 0.1), FAR: (0.1, 0.7, 0.2)}
CONE_STEPS = 6  # triangles across a cone


def sim_markers(stamp, frame_id, pose, ranges, config, path):
    """pose (x, y, heading); ranges (3,) metres; path [(x, y), ...]."""
    x, y, heading = pose
    out = MarkerArray()
    robot = _marker(stamp, frame_id, 'robot', 0, Marker.ARROW, (0.2, 0.4, 1.0))
    robot.pose.position.x, robot.pose.position.y = x, y
    robot.pose.orientation.z = math.sin(heading / 2)
    robot.pose.orientation.w = math.cos(heading / 2)
    robot.scale.x, robot.scale.y, robot.scale.z = 0.12, 0.04, 0.04
    out.markers.append(robot)
    half = math.radians(max(config.cone_deg, 1.0)) / 2
    winners = winning_sets(ranges, config.min_range_m, config.max_range_m)
    for k, (offset, r) in enumerate(zip(config.sonar_angles_deg, ranges, strict=True)):
        colour = SET_COLOURS[int(winners[k])]
        cone = _marker(stamp, frame_id, 'sonar', k, Marker.TRIANGLE_LIST, colour,
                       alpha=0.25 if math.isinf(r) else 0.6)
        length = min(max(r, 0.0), config.max_range_m)
        a = heading + math.radians(offset)
        edges = np.linspace(a - half, a + half, CONE_STEPS + 1)
        for a0, a1 in zip(edges[:-1], edges[1:], strict=True):
            cone.points += [Point(x=x, y=y),
                            Point(x=x + length * math.cos(a0), y=y + length * math.sin(a0)),
                            Point(x=x + length * math.cos(a1), y=y + length * math.sin(a1))]
        cone.pose.orientation.w = 1.0
        cone.scale.x = cone.scale.y = cone.scale.z = 1.0
        out.markers.append(cone)
    trail = _marker(stamp, frame_id, 'path', 0, Marker.LINE_STRIP, (0.2, 0.4, 1.0))
    trail.points = [Point(x=float(px), y=float(py)) for px, py in path]
    trail.pose.orientation.w = 1.0
    trail.scale.x = 0.01
    out.markers.append(trail)
    return out


def _marker(stamp, frame_id, ns, marker_id, kind, rgb, alpha=0.9):
    m = Marker()
    m.header.stamp = stamp
    m.header.frame_id = frame_id
    m.ns, m.id, m.type, m.action = ns, marker_id, kind, Marker.ADD
    m.color = ColorRGBA(r=rgb[0], g=rgb[1], b=rgb[2], a=alpha)
    return m
