"""What a careless user or a local attacker can do to the running graph, over real DDS:
links in the save folder, parameters set at run time, poses that teleport, forged tables,
huge maps, bursts of save calls and restarted drivers."""

import math
import signal
import time

import numpy as np
import pytest
import yaml
from geometry_msgs.msg import Twist
from helpers import PARAMS, answered, front_rule_table, wait_for
from rclpy.parameter import Parameter
from sensor_msgs.msg import Range
from std_srvs.srv import Trigger

from fql_policy.qtable import digest
from fql_sonar.ros.messages import CMD_VEL_QOS, SONAR_QOS, SONAR_TOPICS, scan_ranges

pytestmark = pytest.mark.ros
LEARNER = ('--params-file', PARAMS / 'learner.yaml')
ROBOT = (*LEARNER, '-p', "reset_service:=''", '-p', 'autosave_steps:=0')
SIM = ('--params-file', PARAMS / 'sim.yaml')


def learner_saving_beside_a_link(launch, tmp_path, link):
    """A learner whose save folder holds a link at `link` (relative to it) to a victim
    file: (the learner, the victim) once the learner has exited."""
    save = tmp_path / 'save'
    save.mkdir()
    victim = tmp_path / 'victim.txt'
    victim.write_text('precious\n')
    (save / link).symlink_to(victim)
    learner = launch('fql_policy', 'learner', *LEARNER, '-p', f'save_path:={save}/q.yaml',
                     '-p', "reset_service:=''")
    assert learner.wait(30) == 2, learner.output()
    assert victim.read_text() == 'precious\n'
    return learner, victim


def test_a_lock_file_planted_as_a_link_is_refused_and_its_target_kept(launch, tmp_path):
    learner, _ = learner_saving_beside_a_link(launch, tmp_path, '.q.yaml.lock')
    assert 'q.yaml.lock is a symbolic link: remove it' in learner.output()


def test_a_save_path_that_is_a_link_is_refused_before_anything_is_read(launch, tmp_path):
    learner, victim = learner_saving_beside_a_link(launch, tmp_path, 'q.yaml')
    assert f'is a symbolic link (to {victim})' in learner.output()
    assert not (tmp_path / 'save' / 'q.yaml.bak').exists()


def set_params(probe, node, **values):
    """What `ros2 param set` sends: [(successful, reason)] a parameter each."""
    from rclpy.parameter_client import AsyncParameterClient

    client = AsyncParameterClient(probe.node, node)
    assert client.wait_for_services(20), f'{node} parameter services'
    future = client.set_parameters([Parameter(k, value=v) for k, v in values.items()])
    wait_for(future.done, what=f'{node} set_parameters')
    return [(r.successful, r.reason) for r in future.result().results]


@pytest.mark.parametrize(('name', 'value'), [
    ('gamma', 0.5), ('memory_block_m', 0.3), ('sonar_memory', True),
    ('save_path', '/tmp/elsewhere.yaml'), ('use_sim_time', True)])
def test_a_parameter_read_at_start_refuses_a_change(launch, probe, tmp_path, name, value):
    learner = launch('fql_policy', 'learner', *ROBOT, '-p', f'save_path:={tmp_path}/q.yaml')
    learner.wait_output('learning with fusion')
    assert set_params(probe, 'learner', **{name: value}) == [
        (False, f'{name} takes effect at start: restart the node with -p {name}:=...')]


def test_a_speed_set_at_run_time_drives_the_next_command(launch, probe, tmp_path):
    launch('fql_policy', 'learner', *ROBOT, '--params-file', front_rule_table(tmp_path),
           '-p', 'learning:=false')
    cmds = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    pubs = [probe.node.create_publisher(Range, t, SONAR_QOS) for t in SONAR_TOPICS]
    wait_for(lambda: all(p.get_subscription_count() for p in pubs), what='the learner')

    def send():
        stamp = probe.node.get_clock().now().to_msg()
        for pub, msg in zip(pubs, scan_ranges(stamp, [2.0] * 3, 0.02, 2.5), strict=True):
            pub.publish(msg)

    assert answered(cmds, send) == 'forward' and cmds[-1].linear.x == pytest.approx(0.1)
    assert set_params(probe, 'learner', linear_speed=0.25) == [(True, '')]
    answered(cmds, send)
    assert cmds[-1].linear.x == pytest.approx(0.25)


def test_a_q_table_set_at_run_time_is_checked_as_a_loaded_one(launch, probe, tmp_path):
    learner = launch('fql_policy', 'learner', *ROBOT, '-p', f'save_path:={tmp_path}/q.yaml')
    learner.wait_output('learning with fusion')
    [(ok, reason)] = set_params(probe, 'learner', q_table=[math.nan] * 81)
    assert not ok and reason == 'q_table: q_table holds NaN or inf'
    [(ok, reason)] = set_params(probe, 'learner', q_table=[1.0] * 80)
    assert not ok and 'q_table has 80 values' in reason


def test_the_sim_and_the_driver_refuse_a_change_they_would_not_apply(launch, probe, tmp_path):
    launch('fql_sim', 'sim', *SIM, '-p', 'mode:=realtime')
    assert set_params(probe, 'sim', rate_hz=50.0) == [
        (False, 'rate_hz takes effect at start: restart the node with -p rate_hz:=...')]
    launch('cr6_driver', 'driver', '-p', f'port:={tmp_path}/unplugged')
    assert set_params(probe, 'cr6_driver', stride_m=0.08) == [
        (False, 'stride_m takes effect at start: restart the node with -p stride_m:=...')]


def memory_run(launch, probe, tmp_path, bad_pose):
    """A wall heard 30 cm ahead, then silent as the heading turns 10 degrees; with one
    bad pose between. Returns the answers to the silent scans."""
    from nav_msgs.msg import Odometry

    from fql_sonar.ros.odometry import ODOM_QOS, odometry_message

    # A long odom_timeout: on a loaded machine the test's scans may come further apart
    # than the robot's 0.1 s, and a pose older than the timeout turns the memory off.
    learner = launch('fql_policy', 'learner', *ROBOT, '--params-file', front_rule_table(tmp_path),
                     '-p', 'learning:=false', '-p', 'sonar_hold_scans:=3',
                     '-p', 'sonar_memory:=true', '-p', 'odom_timeout:=5.0')
    cmds = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    pubs = [probe.node.create_publisher(Range, t, SONAR_QOS) for t in SONAR_TOPICS]
    odom = probe.node.create_publisher(Odometry, 'odom', ODOM_QOS)
    wait_for(lambda: all(p.get_subscription_count() for p in pubs)
             and odom.get_subscription_count(), what="the learner's readers")

    def answer(front, yaw_deg, pose=(1.0, 1.0)):
        def send():
            stamp = probe.node.get_clock().now().to_msg()
            odom.publish(odometry_message(stamp, *pose, math.radians(yaw_deg)))
            for pub, msg in zip(pubs, scan_ranges(stamp, [2.0, front, 2.0], 0.02, 2.5),
                                strict=True):
                pub.publish(msg)
        return answered(cmds, send)

    wait_for(lambda: answer(0.3, 0.0) == 'turn', what='a turn at the heard wall')
    answers = [answer(math.inf, 10.0)]
    answers.append(answer(math.inf, 10.0, bad_pose))
    answers += [answer(math.inf, 10.0) for _ in range(4)]
    return learner, answers


def test_a_pose_that_teleports_is_refused_and_the_memory_keeps_the_wall(launch, probe,
                                                                         tmp_path):
    learner, answers = memory_run(launch, probe, tmp_path, bad_pose=(1.0, 2.0))  # 1 m aside
    assert 'forward' not in answers, (answers, learner.output())
    assert 'it lies 1.000 m from the last pose' in learner.output()


@pytest.mark.parametrize(('field', 'value', 'message'), [
    ('header.frame_id', 'map', "frames 'map' -> 'base_link', this learner reads 'odom'"),
    ('child_frame_id', 'laser', "frames 'odom' -> 'laser', this learner reads"),
    ('header.stamp.sec', 'future', 's ahead of this node\'s clock'),
])
def test_odometry_in_other_frames_or_from_the_future_is_dropped(launch, probe, tmp_path, field,
                                                               value, message):
    from nav_msgs.msg import Odometry

    from fql_sonar.ros.odometry import ODOM_QOS, odometry_message

    learner = launch('fql_policy', 'learner', *ROBOT, '-p', 'sonar_memory:=true',
                     '-p', f'save_path:={tmp_path}/q.yaml')
    odom = probe.node.create_publisher(Odometry, 'odom', ODOM_QOS)
    wait_for(odom.get_subscription_count, what="the learner's odom reader")
    msg = odometry_message(probe.node.get_clock().now().to_msg(), 1.0, 1.0, 0.0)
    if value == 'future':
        msg.header.stamp.sec += 100000
    elif field == 'header.frame_id':
        msg.header.frame_id = value
    else:
        msg.child_frame_id = value

    def refused():
        odom.publish(msg)
        return message in learner.output()

    wait_for(refused, what=message)
    assert 'odometry on odom: the sonar memory is on' not in learner.output()


def forged_table(tmp_path, **changes):
    """The shipped table with changes in its recipe (or, for fusion, its own), and the
    digest recomputed."""
    doc = yaml.safe_load((PARAMS / 'q_table.yaml').read_text())
    params = doc['learner']['ros__parameters']
    for key, value in changes.items():
        if key == 'recipe':
            params['recipe'] = value
        elif key == 'fusion':
            params['fusion'] = value
        else:
            params['recipe'][key] = value
    params['digest'] = digest(params)
    path = tmp_path / 'forged.yaml'
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


@pytest.mark.parametrize(('changes', 'message'), [
    ({'sonar_preset': 'sonar9000'}, "sonar preset must be one of ['hc_sr04', 'ideal']"),
    ({'map_family': 'mars'}, 'map_family must be one of blobs'),
    ({'recipe': 'hc_sr04'}, 'recipe must be a mapping of settings, got str'),
    ({'self_destruct': True}, 'unknown settings self_destruct'),
])
def test_a_forged_table_is_refused_with_one_line(launch, tmp_path, changes, message):
    learner = launch('fql_policy', 'learner', *ROBOT, '--params-file',
                     forged_table(tmp_path, **changes), '-p', 'learning:=false')
    assert learner.wait(30) == 2, learner.output()
    lines = learner.output().strip().splitlines()
    assert len(lines) == 1 and message in lines[0], lines


def test_a_table_run_with_another_fusion_than_it_learned_with_is_warned(launch, tmp_path):
    learner = launch('fql_policy', 'learner', *ROBOT, '--params-file',
                     forged_table(tmp_path, fusion='paper'), '-p', 'learning:=false',
                     '-p', 'sonar_hold_scans:=3')
    learner.wait_output("trained unlike where it runs: fusion 'fql' (here 'paper')")


def test_a_map_file_over_the_size_limit_is_refused_before_loading(launch, tmp_path):
    np.save(tmp_path / 'big.npy', np.zeros((2000, 2000), dtype=np.int8))
    sim = launch('fql_sim', 'sim', *SIM, '-p', f'map_path:={tmp_path}/big.npy')
    assert sim.wait(30) == 2, sim.output()
    assert 'its shape is (2000, 2000): a map has at most 1000 cells a side' in sim.output()


def test_a_burst_of_save_calls_is_answered_every_one(launch, probe, tmp_path):
    launch('fql_policy', 'learner', *ROBOT, '-p', f'save_path:={tmp_path}/q.yaml')
    client = probe.node.create_client(Trigger, '/learner/save')
    assert client.wait_for_service(20)
    # wait_for_service can return before the reply's reader is matched (rmw), and a
    # reply sent then is lost: calls until one is answered, then the burst.
    def answered():
        call = client.call_async(Trigger.Request())
        end = time.monotonic() + 1.0
        while not call.done() and time.monotonic() < end:
            time.sleep(0.02)
        return call.done()

    wait_for(answered, what='a first answer')
    futures = [client.call_async(Trigger.Request()) for _ in range(50)]
    wait_for(lambda: all(f.done() for f in futures), what='50 answers')
    assert all(f.result().success for f in futures)


def test_a_killed_and_restarted_sim_is_not_two_robots(launch, probe, tmp_path):
    first = launch('fql_sim', 'sim', *SIM, '-p', 'mode:=realtime', log='first')
    learner = launch('fql_policy', 'learner', *ROBOT, '-p', f'save_path:={tmp_path}/q.yaml')
    learner.wait_output('learning with fusion')
    wait_for(lambda: probe.node.count_publishers('/sonar/front') == 1, what='the first sim')
    first.signal(signal.SIGKILL)
    first.wait(10)
    launch('fql_sim', 'sim', *SIM, '-p', 'mode:=realtime', log='second')
    # The dead sim stays in the graph for its participant's lease (20 s).
    wait_for(lambda: probe.node.count_publishers('/sonar/front') == 2, what='both in the graph')
    time.sleep(6.5)  # three checks of the publishers (every 2 s) with both in the graph
    assert probe.node.count_publishers('/sonar/front') == 2
    assert 'publishers on' not in learner.output(), learner.output()
