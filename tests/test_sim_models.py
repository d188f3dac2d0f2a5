"""The sim node's sonar and motion models, chosen by parameter, over real DDS."""

import math
from pathlib import Path

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped, Twist
from helpers import PARAMS, wait_for
from sensor_msgs.msg import Range

from fql_sonar import Action
from fql_sonar.ros.messages import CMD_VEL_QOS, SONAR_QOS, action_to_twist

pytestmark = pytest.mark.ros
SIM = ('--params-file', PARAMS / 'sim.yaml')


def test_hc_sr04_and_continuous_motion_by_parameter(launch, probe):
    # Walls always echo (no specular loss, range past the arena): only dropout loses them.
    launch('fql_sim', 'sim', *SIM, '-p', 'sonar_preset:=hc_sr04', '-p', 'motion:=continuous',
           '-p', 'dropout:=0.5', '-p', 'specular_deg:=90.0', '-p', 'max_range_m:=10.0',
           '-p', 'lockstep_timeout:=5.0')
    poses = probe.collect(PoseStamped, 'sim/pose', 10)
    fronts = probe.collect(Range, 'sonar/front', SONAR_QOS)
    pub = probe.node.create_publisher(Twist, 'cmd_vel', CMD_VEL_QOS)
    wait_for(lambda: pub.get_subscription_count() == 1, what='the sim on cmd_vel')
    wait_for(lambda: fronts, what='a first scan')
    marks = []  # poses received before each command
    for k in range(160):  # two turns, 38 strides, then turns: a fresh view at each scan
        marks.append(len(poses))
        count = len(fronts)
        pub.publish(action_to_twist(Action.FORWARD if 2 <= k < 40 else Action.TURN_LEFT,
                                    0.1, 0.8))
        wait_for(lambda c=count: len(fronts) > c, what=f'the scan after command {k}')
    m = fronts[-1]
    assert (m.min_range, m.max_range) == pytest.approx((0.02, 10.0))  # min: the preset's
    yaw = [2 * math.atan2(p.pose.orientation.z, p.pose.orientation.w)
           for p in poses[marks[0] - 1:marks[2]]]
    np.testing.assert_allclose(np.diff(np.unwrap(yaw)), math.radians(15), atol=1e-6)
    xy = np.array([(p.pose.position.x, p.pose.position.y) for p in poses[marks[2] - 1:marks[40]]])
    strides = np.hypot(*np.diff(xy, axis=0).T)
    assert set(np.round(strides[strides > 0], 6)) == {0.04}  # the gait's stride, off the grid
    # dropout:=0.5 overrides the preset's 0.02: about half the readings are lost.
    lost = np.mean([math.isinf(f.range) for f in fronts])
    assert 0.35 < lost < 0.65, lost


@pytest.mark.parametrize('param, message', [
    ('sonar_preset:=sonarX', "sonar preset must be one of ['hc_sr04', 'ideal'], got 'sonarX'"),
    ('motion:=hover', "motion must be one of ['continuous', 'grid'], got 'hover'"),
    ('dropout:=1.5', 'parameter dropout'),
    ('stride_m:=0.5', 'stride_m must be in (0, cell_m]'),
    ('world:=cubes', "parameter world must be grid or shapes, got 'cubes'"),
    ('echo_beam_deg:=95.0', 'parameter echo_beam_deg'),
])
def test_a_bad_model_parameter_is_refused_by_name(launch, param, message):
    sim = launch('fql_sim', 'sim', *SIM, '-p', param)
    assert sim.wait(20) != 0
    assert message in sim.output()


def test_the_shape_world_by_parameter_hears_with_its_echo_model(launch, probe):
    from nav_msgs.msg import OccupancyGrid
    from rclpy.qos import DurabilityPolicy, QoSProfile

    # Every kind of target silenced: the room's walls, corners and edges send nothing back.
    launch('fql_sim', 'sim', *SIM, '-p', 'world:=shapes', '-p', 'motion:=continuous',
           '-p', 'sonar_preset:=hc_sr04', '-p', 'map_family:=rooms', '-p', 'dropout:=0.0',
           '-p', 'crosstalk:=0.0', '-p', 'echo_plane_deg:=0.0', '-p', 'echo_beam_deg:=0.0',
           '-p', 'echo_edge_m:=0.0', '-p', 'lockstep_timeout:=5.0')
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    maps = probe.collect(OccupancyGrid, 'map', latched)
    scans = [probe.collect(Range, f'sonar/{side}', SONAR_QOS) for side in ('left', 'front',
                                                                          'right')]
    pub = probe.node.create_publisher(Twist, 'cmd_vel', CMD_VEL_QOS)
    wait_for(lambda: pub.get_subscription_count() == 1 and maps, what='the shape sim')
    for k in range(30):
        count = len(scans[1])
        pub.publish(action_to_twist(Action.TURN_LEFT, 0.1, 0.8))
        wait_for(lambda c=count: len(scans[1]) > c, what=f'the scan after command {k}')
    assert maps[0].info.resolution == pytest.approx(0.15)  # drawn for the 44 cm CR-6
    assert scans[1][-1].field_of_view == 0.0  # 2 x echo_beam_deg
    # A plane is heard only within 0 degrees of its normal, a corner within none of the
    # beam: a full turn and a half hears nothing at all.
    assert all(math.isinf(m.range) for side in scans for m in side[1:])


def test_the_shape_world_refuses_the_grid_motion_by_name(launch):
    sim = launch('fql_sim', 'sim', *SIM, '-p', 'world:=shapes', '-p', 'motion:=grid')
    assert sim.wait(20) != 0
    assert "parameter motion must be continuous with world shapes" in sim.output()


@pytest.mark.parametrize(('world', 'models'), [('shapes', ['hc_sr04', 'continuous']),
                                               ('grid', ['ideal', 'grid'])])
def test_each_world_has_its_own_sonar_and_motion_unless_given(launch, probe, world, models):
    # As train's --world: the shape world is the CR-6's, with its sonar and its gait.
    from rclpy.parameter import parameter_value_to_python
    from rclpy.parameter_client import AsyncParameterClient

    launch('fql_sim', 'sim', *SIM, '-p', f'world:={world}')
    client = AsyncParameterClient(probe.node, 'sim')
    assert client.wait_for_services(60), 'the sim\'s parameter services'
    future = client.get_parameters(['sonar_preset', 'motion'])
    wait_for(future.done, what='the sim\'s sonar_preset and motion')
    assert [parameter_value_to_python(v) for v in future.result().values] == models


def test_the_shape_world_refuses_a_calibration_it_cannot_read_by_name(launch, tmp_path):
    missing = tmp_path / 'mine.yaml'
    sim = launch('fql_sim', 'sim', *SIM, '-p', 'world:=shapes', '-p', 'motion:=continuous',
                 '-p', f'calibration_path:={missing}')
    assert sim.wait(20) != 0
    assert f'cannot read calibration {missing}' in sim.output()


def test_a_relative_calibration_is_held_as_the_path_it_names(launch, probe, tmp_path):
    from rclpy.parameter import parameter_value_to_python
    from rclpy.parameter_client import AsyncParameterClient

    from cr6_driver.kinematics import default_calibration

    (tmp_path / 'mine.yaml').write_text(Path(default_calibration()).read_text())
    launch('fql_sim', 'sim', *SIM, '-p', 'world:=shapes', '-p', 'motion:=continuous',
           '-p', 'calibration_path:=mine.yaml')  # the process runs in tmp_path
    client = AsyncParameterClient(probe.node, 'sim')
    assert client.wait_for_services(20), 'the sim\'s parameter services'
    future = client.get_parameters(['calibration_path'])
    wait_for(future.done, what='the sim\'s calibration_path')
    held = parameter_value_to_python(future.result().values[0])
    assert held == str(tmp_path / 'mine.yaml')  # what a learner's recipe records


SHAPES = ('-p', 'world:=shapes', '-p', 'motion:=continuous', '-p', 'sonar_preset:=hc_sr04')


@pytest.mark.parametrize('params, message', [
    (['sonar_box_path:=box.yaml'], 'parameter sonar_box_path is read only with sonar_box true'),
    (['sonar_box:=true', 'sonar_box_path:=none.yaml'], 'cannot read sonar box'),
    (['sonar_box:=true', 'sonar_box_path:=box.yaml'],
     "the nominal edge_m 0.5 lies outside the sonar box's [0.1, 0.3]"),
])
def test_the_shape_world_refuses_a_sonar_box_it_cannot_use_by_name(launch, tmp_path, params,
                                                                    message):
    (tmp_path / 'box.yaml').write_text('edge_m: {low: 0.1, high: 0.3, why: measured}\n')
    sim = launch('fql_sim', 'sim', *SIM, *SHAPES, *(a for p in params for a in ('-p', p)))
    assert sim.wait(20) != 0
    assert message in sim.output()


def test_a_learner_records_the_measured_box_its_sim_draws_from(launch, tmp_path):
    from fql_policy.qtable import load_q_table

    (tmp_path / 'box.yaml').write_text('edge_m: {low: 0.2, high: 0.6, why: measured}\n'
                                       'dropout: {low: 0.02, high: 0.02, why: measured}\n')
    launch('fql_sim', 'sim', *SIM, *SHAPES, '-p', 'sonar_box:=true',
           '-p', 'sonar_box_path:=box.yaml', '-p', 'map_family:=rooms')
    learner = launch('fql_policy', 'learner', '--params-file', PARAMS / 'learner.yaml',
                     '-p', 'max_episodes:=2', '-p', 'steps_per_episode:=20',
                     '-p', f'save_path:={tmp_path}/q.yaml')
    assert learner.wait(90) == 0, learner.output()
    recipe = load_q_table(tmp_path / 'q.yaml')[1]['recipe']
    assert recipe['sonar_box_path'] == str(tmp_path / 'box.yaml')
    assert (recipe['box_edge_m'], recipe['box_dropout']) == ([0.2, 0.6], [0.02, 0.02])
    assert recipe['box_plane_deg'] == [18.0, 30.0]  # the numbers it leaves out: SONAR_BOX
