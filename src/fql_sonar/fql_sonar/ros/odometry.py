"""nav_msgs/Odometry as the sim and the driver publish it and the learner reads it:
frames `odom` and `base_link` (REP 105), the pose in the message (no tf2 here)."""

import math

from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile

ODOM_TOPIC = 'odom'
ODOM_QOS = QoSProfile(depth=10)  # reliable: a lost pose would read as odometry gone
ODOM_FRAME, BASE_FRAME = 'odom', 'base_link'


def odometry_message(stamp, x, y, yaw, forward_mps=0.0, turn_radps=0.0):
    """An Odometry at (x, y) m, heading yaw rad, moving at the given speeds."""
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = ODOM_FRAME
    msg.child_frame_id = BASE_FRAME
    msg.pose.pose.position.x, msg.pose.pose.position.y = float(x), float(y)
    msg.pose.pose.orientation.z = math.sin(yaw / 2)
    msg.pose.pose.orientation.w = math.cos(yaw / 2)
    msg.twist.twist.linear.x = float(forward_mps)
    msg.twist.twist.angular.z = float(turn_radps)
    return msg


def read_pose(msg):
    """(x, y, yaw) of an Odometry; ValueError if it is not a pose in the plane."""
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    values = (p.x, p.y, q.z, q.w)
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f'odometry pose is not finite: position ({p.x}, {p.y}), '
                         f'orientation z {q.z} w {q.w}')
    norm = math.hypot(q.z, q.w)
    if abs(norm - 1.0) > 1e-3 or abs(q.x) > 1e-3 or abs(q.y) > 1e-3:
        raise ValueError('odometry orientation is not a unit turn about z: '
                         f'({q.x}, {q.y}, {q.z}, {q.w})')
    return p.x, p.y, 2.0 * math.atan2(q.z, q.w)
