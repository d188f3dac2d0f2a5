"""The sonar topics' ROS side: names, frames, QoS, Range and Twist conversion.

The sim and the driver both publish through this module, so they cannot drift apart.
"""

import math

from geometry_msgs.msg import Twist
from rclpy.qos import QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import Range

from fql_sonar.actions import Action

SONAR_TOPICS = ('sonar/left', 'sonar/front', 'sonar/right')
SONAR_FRAMES = ('sonar_left_link', 'sonar_front_link', 'sonar_right_link')
SONAR_QOS = qos_profile_sensor_data  # best effort, keep last 5
CMD_VEL_QOS = QoSProfile(depth=10)  # reliable
FIELD_OF_VIEW = 0.26  # rad, a 15 degree cone


def make_range(stamp, frame_id, range_m, min_range_m, max_range_m, fov=FIELD_OF_VIEW):
    """A Range with REP 117 values: +inf past max_range, -inf below min_range."""
    msg = Range()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.radiation_type = Range.ULTRASOUND
    msg.field_of_view = float(fov)
    msg.min_range = float(min_range_m)
    msg.max_range = float(max_range_m)
    r = float(range_m)
    if r > max_range_m:
        r = math.inf
    elif r < min_range_m:
        r = -math.inf
    msg.range = r
    return msg


def scan_ranges(stamp, ranges_m, min_range_m, max_range_m, fov=FIELD_OF_VIEW):
    """Three Range messages (left, front, right) that share one stamp."""
    return [
        make_range(stamp, frame, r, min_range_m, max_range_m, fov)
        for frame, r in zip(SONAR_FRAMES, ranges_m, strict=True)
    ]


# (linear.x, angular.z) signs of each action; REP 103: +angular.z turns left.
_TWIST_SIGNS = {Action.FORWARD: (1.0, 0.0), Action.TURN_LEFT: (0.0, 1.0),
                Action.TURN_RIGHT: (0.0, -1.0)}


def action_to_twist(action, linear_speed, angular_speed):
    """Twist for an action; None gives the all-zero stop."""
    msg = Twist()
    if action is not None:
        lin, ang = _TWIST_SIGNS[Action(action)]
        msg.linear.x = lin * linear_speed
        msg.angular.z = ang * angular_speed
    return msg


def twist_to_action(msg):
    """Action of a Twist, or None for stop (all zero).

    Raises ValueError for NaN or inf, or for a motion the robot cannot make
    (backwards, sideways): the caller must not move.
    """
    values = (msg.linear.x, msg.linear.y, msg.linear.z,
              msg.angular.x, msg.angular.y, msg.angular.z)
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f'Twist holds NaN or inf: linear.x={msg.linear.x} '
                         f'angular.z={msg.angular.z}')
    if msg.angular.z > 0:
        return Action.TURN_LEFT
    if msg.angular.z < 0:
        return Action.TURN_RIGHT
    if msg.linear.x > 0:
        return Action.FORWARD
    if any(values):
        raise ValueError(f'Twist asks for a motion the robot cannot make: {values}')
    return None
