"""The node graph over real DDS: sim, learner and an independent probe node."""

import math
import signal

import numpy as np
import pytest
import yaml
from geometry_msgs.msg import PoseStamped, Twist
from helpers import PARAMS, wait_for
from nav_msgs.msg import OccupancyGrid
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Range

from fql_policy.qtable import load_q_table, save_q_table
from fql_sonar.ros.messages import CMD_VEL_QOS, SONAR_QOS, SONAR_TOPICS, action_to_twist

pytestmark = pytest.mark.ros
SIM = ('--params-file', PARAMS / 'sim.yaml')
LEARNER = ('--params-file', PARAMS / 'learner.yaml')


def stamp(msg):
    return (msg.header.stamp.sec, msg.header.stamp.nanosec)


def test_sonar_topics_types_units_frames_qos_and_shared_stamps(launch, probe):
    launch('fql_sim', 'sim', *SIM, '-p', 'mode:=realtime', '-p', 'rate_hz:=20.0')
    got = {t: probe.collect(Range, t, SONAR_QOS) for t in SONAR_TOPICS}
    wait_for(lambda: all(len(v) >= 5 for v in got.values()), what='Range messages')
    for topic, frame in zip(SONAR_TOPICS, ('left', 'front', 'right'), strict=True):
        m = got[topic][0]
        assert m.header.frame_id == f'sonar_{frame}_link'
        assert m.radiation_type == Range.ULTRASOUND
        assert m.field_of_view == pytest.approx(0.26)  # one ray: the HC-SR04's 15 degrees
        assert (m.min_range, m.max_range) == pytest.approx((0.02, 2.5))
        assert all(m.min_range <= r.range <= m.max_range or math.isinf(r.range)
                   for r in got[topic])
    stamps = [{stamp(m) for m in got[t]} for t in SONAR_TOPICS]
    assert len(stamps[0] & stamps[1] & stamps[2]) >= 3  # one stamp per scan
    for topic in SONAR_TOPICS:
        (info,) = probe.node.get_publishers_info_by_topic('/' + topic)
        assert info.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
        assert info.topic_type == 'sensor_msgs/msg/Range'
    (sub,) = probe.node.get_subscriptions_info_by_topic('/cmd_vel')
    assert sub.qos_profile.reliability == ReliabilityPolicy.RELIABLE


def test_a_reliable_subscriber_gets_nothing_from_best_effort_sonar(launch, probe):
    launch('fql_sim', 'sim', *SIM, '-p', 'mode:=realtime', '-p', 'rate_hz:=20.0')
    matched = probe.collect(Range, 'sonar/front', SONAR_QOS)
    mismatched = probe.collect(Range, 'sonar/front', QoSProfile(depth=5))
    wait_for(lambda: len(matched) >= 10, what='best-effort Range messages')
    assert mismatched == []  # why every consumer must use SONAR_QOS


def test_map_is_latched_and_cmd_vel_steps_the_lockstep_sim(launch, probe):
    launch('fql_sim', 'sim', *SIM, '-p', 'lockstep_timeout:=5.0')
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    maps = probe.collect(OccupancyGrid, 'map', latched)
    poses = probe.collect(PoseStamped, 'sim/pose', 10)
    fronts = probe.collect(Range, 'sonar/front', SONAR_QOS)
    (grid,) = wait_for(lambda: maps, what='the latched map')
    assert (grid.info.width, grid.info.height) == (40, 40)
    assert grid.info.resolution == pytest.approx(0.1)
    assert set(grid.data) == {0, 100}
    pub = probe.node.create_publisher(Twist, 'cmd_vel', CMD_VEL_QOS)
    wait_for(lambda: pub.get_subscription_count() == 1, what='the sim on cmd_vel')
    wait_for(lambda: fronts, what='a first scan')  # a timeout resend if the first was missed
    for k in range(1, 6):
        count = len(fronts)
        pub.publish(action_to_twist(1, 0.1, 0.8))  # turn left
        wait_for(lambda c=count: len(fronts) > c, what=f'the scan after command {k}')
    yaw = [2 * math.atan2(p.pose.orientation.z, p.pose.orientation.w) for p in poses[-6:]]
    turns = np.diff(np.unwrap(yaw))
    np.testing.assert_allclose(turns, math.pi / 4, atol=1e-6)


def test_a_late_pose_subscriber_gets_the_pose_with_the_resent_scan(launch, probe):
    launch('fql_sim', 'sim', *SIM, '-p', 'lockstep_timeout:=0.5')
    fronts = probe.collect(Range, 'sonar/front', SONAR_QOS)
    wait_for(lambda: fronts, what='a first scan')  # its pose went out with it, unheard
    poses = probe.collect(PoseStamped, 'sim/pose', 10)
    wait_for(lambda: poses, what='a pose resent with the scan')
    assert poses[0].header.stamp == fronts[0].header.stamp  # the same step's


def test_nan_twist_is_rejected_and_the_robot_does_not_move(launch, probe):
    sim = launch('fql_sim', 'sim', *SIM, '-p', 'lockstep_timeout:=5.0')
    poses = probe.collect(PoseStamped, 'sim/pose', 10)
    pub = probe.node.create_publisher(Twist, 'cmd_vel', CMD_VEL_QOS)
    wait_for(lambda: pub.get_subscription_count() == 1, what='the sim on cmd_vel')
    wait_for(lambda: poses, what='the first pose')
    bad = Twist()
    bad.linear.x = math.nan
    pub.publish(bad)
    sim.wait_output('cmd_vel rejected, not moving: Twist holds NaN or inf')
    assert len({(p.pose.position.x, p.pose.position.y, p.pose.orientation.z) for p in poses}) == 1


def run_training(launch, tmp_path, episodes, *extra):
    out = tmp_path / 'q.yaml'
    launch('fql_sim', 'sim', *SIM)
    learner = launch('fql_policy', 'learner', *LEARNER, '-p', f'max_episodes:={episodes}',
                     '-p', f'save_path:={out}', *extra)
    assert learner.wait(120) == 0, learner.output()
    return out, learner


def greedy_survival(q):
    from fql_policy.evaluate import run_episodes, summarise
    from fql_policy.policies import Greedy
    from fql_sim.config import WorldConfig

    result, _ = run_episodes(Greedy(q, 'fql'),
                             WorldConfig(steps_per_episode=300), list(range(10_000, 10_040)),
                             np.random.default_rng(0))
    return summarise(result)


def test_training_through_ros_improves_the_table(launch, tmp_path):
    out, learner = run_training(launch, tmp_path, 40)
    q, meta = load_q_table(out)
    assert meta['episodes'] == 40 and meta['steps'] > 1000
    assert 'episodes 40' in learner.output()
    before = greedy_survival(np.zeros((27, 3)))
    after = greedy_survival(q)
    assert after['mean_steps_before_collision'] > 2 * before['mean_steps_before_collision']
    assert after['survival_rate'] > before['survival_rate'] + 0.5


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_a_signal_saves_the_table(launch, tmp_path, sig):
    out = tmp_path / 'q.yaml'
    launch('fql_sim', 'sim', *SIM)
    learner = launch('fql_policy', 'learner', *LEARNER, '-p', f'save_path:={out}',
                     '-p', 'autosave_steps:=0')
    learner.wait_output('episodes 10')
    assert not out.exists()  # no autosave: only the signal can have written it
    learner.signal(sig)
    assert learner.wait() == 0
    _, meta = load_q_table(out)
    assert meta['episodes'] >= 10 and meta['steps'] > 0


def publish_scan(pub_list, probe, ranges):
    from fql_sonar.ros.messages import scan_ranges

    now = probe.node.get_clock().now().to_msg()
    for pub, msg in zip(pub_list, scan_ranges(now, ranges, 0.02, 2.5), strict=True):
        pub.publish(msg)


def test_nan_and_stale_scans_stop_the_robot_without_a_crash(launch, probe):
    learner = launch('fql_policy', 'learner', *LEARNER, '-p', 'sensor_timeout:=1.0',
                     '-p', "reset_service:=''", '-p', 'autosave_steps:=0')
    cmds = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    pubs = [probe.node.create_publisher(Range, t, SONAR_QOS) for t in SONAR_TOPICS]
    wait_for(lambda: all(p.get_subscription_count() for p in pubs), what='the learner')

    def moving(t):
        return t.linear.x != 0.0 or t.angular.z != 0.0

    def answer_to(ranges, move):
        count = len(cmds)

        def answered():
            # Best effort: a scan sent before both ends matched is lost, so send
            # again until answered. Watchdog stops may come in between.
            publish_scan(pubs, probe, ranges)
            return any(moving(c) == move for c in cmds[count:])

        return wait_for(answered, what=f'{"a move" if move else "a stop"} after {ranges}')

    answer_to([2.0, 2.0, 2.0], move=True)
    answer_to([2.0, math.nan, 2.0], move=False)  # well within sensor_timeout: not the watchdog
    learner.wait_output('invalid scan [2.0, nan, 2.0]: stopping, not learning')
    answer_to([2.0, 2.0, 2.0], move=True)
    count = len(cmds)  # now go silent: the watchdog must stop the robot
    wait_for(lambda: len(cmds) > count and not moving(cmds[-1]), what='a stop after silence')
    learner.wait_output('no sonar scan for 1.0 s')
    assert learner.popen.poll() is None


@pytest.mark.parametrize(('field', 'value', 'message'), [
    ('q_table_shape', [27, 4], 'q_table_shape is [27, 4], this model needs [27, 3]'),
    ('actions', ['forward', 'left', 'right'], 'actions is'),
    ('membership_spread', 900.0, 'membership_spread is 900.0'),
])
def test_a_mismatched_table_is_refused_with_its_message(launch, tmp_path, field, value, message):
    path = tmp_path / 'q.yaml'
    save_q_table(path, np.ones((27, 3)))
    doc = yaml.safe_load(path.read_text())
    doc['learner']['ros__parameters'][field] = value
    path.write_text(yaml.safe_dump(doc))
    learner = launch('fql_policy', 'learner', *LEARNER, '--params-file', path,
                     '-p', 'learning:=false')
    assert learner.wait() == 2
    assert message in learner.output() and 'Traceback' not in learner.output()


def test_a_trained_table_loads_and_runs_without_learning(launch, tmp_path):
    path = tmp_path / 'q.yaml'
    q = np.zeros((27, 3))
    q[:, 1] = 1.0  # always turn left
    save_q_table(path, q, fusion='fql', episodes=7, steps=70)
    launch('fql_sim', 'sim', *SIM)
    learner = launch('fql_policy', 'learner', *LEARNER, '--params-file', path,
                     '-p', 'learning:=false', '-p', 'max_episodes:=2')
    assert learner.wait(60) == 0
    assert f'running (no learning) with fusion fql from the table in {path}' in learner.output()
    assert 'collision rate 0.00' in learner.output()  # spinning in place never collides
    assert load_q_table(path)[1]['episodes'] == 7  # not overwritten


def test_a_slow_first_decision_does_not_change_what_the_learner_learns(launch, tmp_path,
                                                                       monkeypatch):
    # A first decision that compiles for seconds (cold numba caches, a fresh clone) used
    # to let the watchdog put a second scan in flight: every scan after it was answered
    # with the action of the one before, and the table came out different.
    tables = []
    for cold in (False, True):
        sim = launch('fql_sim', 'sim', *SIM)
        if cold:
            monkeypatch.setenv('NUMBA_CACHE_DIR', str(tmp_path / 'cold-numba-cache'))
        out = tmp_path / f'q{int(cold)}.yaml'
        learner = launch('fql_policy', 'learner', *LEARNER, '-p', 'max_episodes:=10',
                         '-p', f'save_path:={out}', '-p', 'autosave_steps:=0')
        assert learner.wait(120) == 0, learner.output()
        monkeypatch.delenv('NUMBA_CACHE_DIR', raising=False)
        sim.stop()
        tables.append(load_q_table(out))
        assert 'stamps differ' not in learner.output(), learner.output()
    (q_warm, warm), (q_cold, cold) = tables
    assert cold['steps'] == warm['steps'] > 100
    np.testing.assert_array_equal(q_cold, q_warm)


def test_the_range_field_of_view_is_the_modelled_cone(launch, probe):
    launch('fql_sim', 'sim', *SIM, '-p', 'mode:=realtime', '-p', 'sonar_preset:=hc_sr04')
    got = probe.collect(Range, SONAR_TOPICS[1], SONAR_QOS)
    wait_for(lambda: got, what='a Range message')
    assert got[0].field_of_view == pytest.approx(math.radians(30.0))
