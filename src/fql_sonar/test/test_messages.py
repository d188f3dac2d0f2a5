import math

import pytest

pytest.importorskip('rclpy')

from builtin_interfaces.msg import Time  # noqa: E402
from geometry_msgs.msg import Twist  # noqa: E402
from rclpy.qos import ReliabilityPolicy  # noqa: E402
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from sensor_msgs.msg import Range  # noqa: E402

from fql_sonar import Action  # noqa: E402
from fql_sonar.ros.messages import (  # noqa: E402
    CMD_VEL_QOS,
    SONAR_QOS,
    action_to_twist,
    make_range,
    read_range,
    scan_ranges,
    set_reading,
    twist_to_action,
)


def test_range_fields_and_rep117():
    stamp = Time(sec=3, nanosec=5)
    msg = make_range(stamp, 'sonar_front_link', 1.2, 0.02, 2.5)
    assert msg.radiation_type == Range.ULTRASOUND
    assert msg.field_of_view == pytest.approx(0.26)
    assert (msg.min_range, msg.max_range) == pytest.approx((0.02, 2.5))
    assert msg.range == pytest.approx(1.2)
    assert make_range(stamp, 'f', math.inf, 0.02, 2.5).range == math.inf
    assert make_range(stamp, 'f', 3.0, 0.02, 2.5).range == math.inf
    assert make_range(stamp, 'f', 0.0, 0.02, 2.5).range == -math.inf
    assert math.isnan(make_range(stamp, 'f', math.nan, 0.02, 2.5).range)


def test_scan_shares_one_stamp_and_has_a_frame_per_sensor():
    msgs = scan_ranges(Time(sec=7), [0.5, 1.0, 1.5], 0.02, 2.5)
    assert [m.header.frame_id for m in msgs] == [
        'sonar_left_link', 'sonar_front_link', 'sonar_right_link']
    assert len({(m.header.stamp.sec, m.header.stamp.nanosec) for m in msgs}) == 1


def test_qos():
    assert SONAR_QOS.reliability == ReliabilityPolicy.BEST_EFFORT and SONAR_QOS.depth == 5
    assert CMD_VEL_QOS.reliability == ReliabilityPolicy.RELIABLE


@pytest.mark.parametrize('action', list(Action) + [None])
def test_twist_round_trip(action):
    assert twist_to_action(action_to_twist(action, 0.1, 0.8)) == action


def test_rep103_left_is_positive():
    assert action_to_twist(Action.TURN_LEFT, 0.1, 0.8).angular.z == pytest.approx(0.8)


@pytest.mark.parametrize(('field', 'value', 'message'), [
    ('linear.x', math.nan, 'NaN or inf: linear.x=nan$'),
    ('angular.z', math.inf, 'NaN or inf: angular.z=inf$'),
    ('angular.x', math.nan, 'NaN or inf: angular.x=nan$'),  # named, whichever it is
    ('linear.x', -0.1, 'cannot make'),
    ('linear.y', 0.1, 'cannot make'),
])
def test_bad_twists_are_refused(field, value, message):
    msg = Twist()
    part, axis = field.split('.')
    setattr(getattr(msg, part), axis, value)
    with pytest.raises(ValueError, match=message):
        twist_to_action(msg)


@pytest.mark.parametrize('frame', ['', 'a', 'ab', 'abc', 'sonar_front_link'])
@pytest.mark.parametrize('reading', [1.25, math.inf, -math.inf, 0.3, math.nan])
def test_read_range_gives_what_rclpy_deserialises(frame, reading):
    data = serialize_message(make_range(Time(sec=5, nanosec=7), frame, reading, 0.02, 2.5))
    msg = deserialize_message(data, Range)
    got = read_range(data)
    assert got.stamp == 5 + 7e-9 == msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
    assert (got.min_range, got.max_range) == (msg.min_range, msg.max_range)
    assert got.range == msg.range or math.isnan(got.range) and math.isnan(msg.range)


def test_read_range_refuses_bytes_that_are_no_range():
    data = serialize_message(make_range(Time(sec=5, nanosec=7), 'front', 1.0, 0.02, 2.5))
    with pytest.raises(ValueError, match='cut short'):
        read_range(data[:30])
    with pytest.raises(ValueError, match='not a CDR'):
        read_range(b'\x07\x07' + data[2:])


def test_set_reading_refills_a_message_at_its_limits():
    msg = make_range(Time(sec=1), 'front', 1.0, 0.02, 2.5)
    assert set_reading(msg, Time(sec=2), 3.0).range == math.inf
    assert set_reading(msg, Time(sec=3), 0.01).range == -math.inf
    assert set_reading(msg, Time(sec=4), 0.5).range == 0.5 and msg.header.stamp.sec == 4


def test_an_odometry_pose_round_trips_and_a_bad_one_is_refused_by_name():
    from fql_sonar.ros.odometry import odometry_message, read_pose

    msg = odometry_message(Time(sec=3), 1.5, -2.0, 2.5)
    x, y, yaw = read_pose(msg)
    assert (x, y) == (1.5, -2.0) and yaw == pytest.approx(2.5, abs=1e-12)
    assert (msg.header.frame_id, msg.child_frame_id) == ('odom', 'base_link')
    msg.pose.pose.position.x = math.nan
    with pytest.raises(ValueError, match='not finite'):
        read_pose(msg)
    msg = odometry_message(Time(sec=3), 0.0, 0.0, 0.0)
    msg.pose.pose.orientation.x = 0.5  # a tilt: not a turn about z
    with pytest.raises(ValueError, match='not a unit turn about z'):
        read_pose(msg)
