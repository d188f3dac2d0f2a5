"""The sim's RViz markers over real DDS: the robot, the cones at their readings, the path."""

import math

import pytest
from geometry_msgs.msg import Twist
from helpers import PARAMS, wait_for
from sensor_msgs.msg import Range
from visualization_msgs.msg import MarkerArray

from fql_sim.markers import SET_COLOURS
from fql_sonar import Action
from fql_sonar.ranges import winning_sets
from fql_sonar.ros.messages import CMD_VEL_QOS, SONAR_QOS, SONAR_TOPICS, action_to_twist

pytestmark = pytest.mark.ros


def test_markers_show_the_robot_its_cones_and_its_path(launch, probe):
    launch('fql_sim', 'sim', '--params-file', PARAMS / 'sim.yaml', '-p', 'lockstep_timeout:=5.0')
    scans = {t: probe.collect(Range, t, SONAR_QOS) for t in SONAR_TOPICS}
    arrays = probe.collect(MarkerArray, 'sim/markers', 10)
    pub = probe.node.create_publisher(Twist, 'cmd_vel', CMD_VEL_QOS)
    wait_for(lambda: pub.get_subscription_count() == 1, what='the sim on cmd_vel')
    wait_for(lambda: scans['sonar/front'], what='a first scan')
    for k in range(4):
        count = len(scans['sonar/front'])
        pub.publish(action_to_twist(Action.TURN_LEFT, 0.1, 0.8))
        wait_for(lambda c=count: len(scans['sonar/front']) > c, what=f'scan {k}')
    count = len(arrays)
    wait_for(lambda: len(arrays) > count, what='markers after the last step')  # 10 Hz timer
    markers = {(m.ns, m.id): m for m in arrays[-1].markers}
    assert set(markers) == {('robot', 0), ('sonar', 0), ('sonar', 1), ('sonar', 2), ('path', 0)}
    assert {m.header.frame_id for m in markers.values()} == {'map'}
    robot = markers[('robot', 0)].pose.position
    for k, topic in enumerate(SONAR_TOPICS):
        reading = scans[topic][-1]
        cone = markers[('sonar', k)]
        tip = cone.points[1]  # the first triangle's far corner: the reading's length
        length = math.hypot(tip.x - robot.x, tip.y - robot.y)
        assert length == pytest.approx(min(reading.range, reading.max_range), abs=1e-6)
        want = SET_COLOURS[int(winning_sets(reading.range, reading.min_range, reading.max_range))]
        assert (cone.color.r, cone.color.g, cone.color.b) == pytest.approx(want)
    assert len(markers[('path', 0)].points) >= 5  # the start and four turns in place


def test_in_the_shape_world_the_cones_leave_the_sonar_mounts_and_the_footprint_is_drawn(
        launch, probe):
    from cr6_driver.kinematics import default_calibration, load_calibration

    launch('fql_sim', 'sim', '--params-file', PARAMS / 'sim.yaml', '-p', 'world:=shapes',
           '-p', 'motion:=continuous', '-p', 'sonar_preset:=hc_sr04', '-p', 'map_family:=rooms',
           '-p', 'lockstep_timeout:=5.0')
    arrays = probe.collect(MarkerArray, 'sim/markers', 10)
    wait_for(lambda: arrays, what='markers')
    markers = {(m.ns, m.id): m for m in arrays[-1].markers}
    robot = markers[('robot', 0)].pose
    heading = 2 * math.atan2(robot.orientation.z, robot.orientation.w)
    c, s = math.cos(heading), math.sin(heading)
    mounts = load_calibration(default_calibration()).sonar_mounts
    for k, (mx, my, _) in enumerate(mounts):
        apex = markers[('sonar', k)].points[0]
        assert (apex.x, apex.y) == pytest.approx(
            (robot.position.x + c * mx - s * my, robot.position.y + s * mx + c * my), abs=1e-6)
    feet = markers[('footprint', 0)].points
    assert len(feet) == 2 * 12  # six body edges and six legs
    reach = max(math.hypot(p.x - robot.position.x, p.y - robot.position.y) for p in feet)
    assert 0.19 < reach < 0.23  # the feet, 0.20-0.22 m out
