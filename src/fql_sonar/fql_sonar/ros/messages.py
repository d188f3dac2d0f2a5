"""The sonar topics' ROS side: names, frames, QoS, Range and Twist conversion.

The sim and the driver both publish through this module, so they cannot drift apart.
"""

import math
import struct
from typing import NamedTuple

from geometry_msgs.msg import Twist
from rclpy.duration import Duration
from rclpy.qos import LivelinessPolicy, QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import Range

from fql_sonar.actions import Action

SONAR_TOPICS = ('sonar/left', 'sonar/front', 'sonar/right')
SONAR_FRAMES = ('sonar_left_link', 'sonar_front_link', 'sonar_right_link')
SONAR_QOS = qos_profile_sensor_data  # best effort, keep last 5
# The sim's and the driver's: their liveliness lapses a second after they die, so a
# learner counts a killed and restarted driver once (a dead participant stays in the
# graph for its 20 s lease). Readers ask for no lease, so any publisher matches them.
SONAR_PUB_QOS = QoSProfile(
    history=SONAR_QOS.history, depth=SONAR_QOS.depth, reliability=SONAR_QOS.reliability,
    durability=SONAR_QOS.durability, liveliness=LivelinessPolicy.AUTOMATIC,
    liveliness_lease_duration=Duration(seconds=1))
CMD_VEL_QOS = QoSProfile(depth=10)  # reliable
FIELD_OF_VIEW = 0.26  # rad, a 15 degree cone


def make_range(stamp, frame_id, range_m, min_range_m, max_range_m, fov=FIELD_OF_VIEW):
    """A Range with REP 117 values: +inf past max_range, -inf below min_range."""
    msg = Range()
    msg.header.frame_id = frame_id
    msg.radiation_type = Range.ULTRASOUND
    msg.field_of_view = float(fov)
    msg.min_range = float(min_range_m)
    msg.max_range = float(max_range_m)
    return set_reading(msg, stamp, range_m)


def set_reading(msg, stamp, range_m):
    """msg (a Range from make_range) with a new stamp and reading, REP 117 at its limits:
    a publisher that sends every scan fills three messages, not builds them."""
    msg.header.stamp = stamp
    r = float(range_m)
    if r > msg.max_range:
        r = math.inf
    elif r < msg.min_range:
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


TWIST_FIELDS = ('linear.x', 'linear.y', 'linear.z', 'angular.x', 'angular.y', 'angular.z')


def twist_to_action(msg):
    """Action of a Twist, or None for stop (all zero).

    Raises ValueError for NaN or inf, or for a motion the robot cannot make
    (backwards, sideways): the caller must not move.
    """
    values = (msg.linear.x, msg.linear.y, msg.linear.z,
              msg.angular.x, msg.angular.y, msg.angular.z)
    bad = [f'{name}={v}' for name, v in zip(TWIST_FIELDS, values, strict=True)
           if not math.isfinite(v)]
    if bad:
        raise ValueError(f'Twist holds NaN or inf: {", ".join(bad)}')
    if msg.angular.z > 0:
        return Action.TURN_LEFT
    if msg.angular.z < 0:
        return Action.TURN_RIGHT
    if msg.linear.x > 0:
        return Action.FORWARD
    if any(values):
        raise ValueError(f'Twist asks for a motion the robot cannot make: {values}')
    return None


class Reading(NamedTuple):
    """What the learner reads of a Range: the stamp in seconds, and the three ranges."""

    stamp: float
    range: float
    min_range: float
    max_range: float


_ENDIAN = {b'\x00\x01': '<', b'\x00\x00': '>'}  # CDR's encapsulation: little, big endian


def read_range(data):
    """A Reading of a serialized sensor_msgs/Range (CDR, as a raw subscription takes it).

    A third of the cost of letting rclpy build the message, its Header and its Time,
    which is a tenth of a lockstep step. ValueError names what is wrong with the bytes.
    """
    order = _ENDIAN.get(bytes(data[:2]))
    if order is None:
        raise ValueError(f'not a CDR message (encapsulation {bytes(data[:4]).hex()})')
    try:
        sec, nanosec, frame_length = struct.unpack_from(order + 'iII', data, 4)
        # The body starts after the 4-byte encapsulation; floats align to 4 within it.
        floats = 4 + (12 + frame_length + 1 + 3) // 4 * 4
        fov, min_range, max_range, range_m = struct.unpack_from(order + '4f', data, floats)
    except struct.error as err:
        raise ValueError(f'a Range of {len(data)} bytes is cut short: {err}') from None
    return Reading(sec + 1e-9 * nanosec, range_m, min_range, max_range)
