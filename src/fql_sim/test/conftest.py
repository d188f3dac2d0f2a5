"""What the sonar tools' tests share: bags written as the recorder writes them."""

import math

import numpy as np
import pytest


def _write_bag(path, ranges, twists=(), headings=()):
    """A rosbag2 (mcap) bag: ranges {sensor: [(t s, m)]}, twists [(t s, linear x)] or
    [(t s, linear x, angular z)], headings [(t s, yaw rad)] on /odom."""
    rosbag2 = pytest.importorskip('rosbags.rosbag2')
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    Range, Header, Time = (types['sensor_msgs/msg/Range'], types['std_msgs/msg/Header'],
                           types['builtin_interfaces/msg/Time'])
    Twist, Vector3 = types['geometry_msgs/msg/Twist'], types['geometry_msgs/msg/Vector3']
    with rosbag2.Writer(path, version=9, storage_plugin=rosbag2.StoragePlugin.MCAP) as w:
        for sensor, readings in ranges.items():
            c = w.add_connection(f'/sonar/{sensor}', 'sensor_msgs/msg/Range', typestore=store)
            for t, r in readings:
                msg = Range(Header(Time(int(t), 0), sensor), 1, 0.26, 0.02, 4.0, r, 0.0)
                w.write(c, int(t * 1e9), store.serialize_cdr(msg, 'sensor_msgs/msg/Range'))
        c = w.add_connection('/cmd_vel', 'geometry_msgs/msg/Twist', typestore=store)
        for t, x, *z in twists:
            msg = Twist(Vector3(x, 0.0, 0.0), Vector3(0.0, 0.0, z[0] if z else 0.0))
            w.write(c, int(t * 1e9), store.serialize_cdr(msg, 'geometry_msgs/msg/Twist'))
        if headings:
            c = w.add_connection('/odom', 'nav_msgs/msg/Odometry', typestore=store)
        for t, yaw in headings:
            msg = odometry(types, Header(Time(int(t), 0), 'odom'), yaw)
            w.write(c, int(t * 1e9), store.serialize_cdr(msg, 'nav_msgs/msg/Odometry'))


def odometry(types, header, yaw):
    Point, Quaternion, Vector3 = (types['geometry_msgs/msg/Point'],
                                  types['geometry_msgs/msg/Quaternion'],
                                  types['geometry_msgs/msg/Vector3'])
    pose = types['geometry_msgs/msg/PoseWithCovariance'](
        types['geometry_msgs/msg/Pose'](Point(0.0, 0.0, 0.0), Quaternion(
            0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))), np.zeros(36))
    twist = types['geometry_msgs/msg/TwistWithCovariance'](
        types['geometry_msgs/msg/Twist'](Vector3(0.0, 0.0, 0.0), Vector3(0.0, 0.0, 0.0)),
        np.zeros(36))
    return types['nav_msgs/msg/Odometry'](header, 'base_link', pose, twist)


@pytest.fixture
def write_bag():
    return _write_bag
