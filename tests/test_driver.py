"""The CR-6 driver through real pyserial on a pty, against the emulator or the test."""

import os
import re
import select
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Twist
from helpers import PARAMS, wait_for
from rclpy.qos import ReliabilityPolicy
from sensor_msgs.msg import Range
from std_msgs.msg import Bool

from cr6_driver.gait import phases
from cr6_driver.kinematics import load_calibration
from cr6_driver.ssc32 import decode_group_move
from fql_policy.qtable import save_q_table
from fql_sonar import Action
from fql_sonar.ros.messages import CMD_VEL_QOS, SONAR_QOS, SONAR_TOPICS, action_to_twist

pytestmark = pytest.mark.ros
CAL = load_calibration(PARAMS / 'cr6_calibration.yaml')


def emulator(launch, tmp_path, *flags):
    link = tmp_path / 'cr6'
    proc = launch.plain('fql_sim', 'emulator', '--link', link, *flags)
    wait_for(link.exists, what='the emulator pty')
    return proc, link


@pytest.fixture
def pty():
    master, slave = os.openpty()
    yield master, os.ttyname(slave)
    os.close(master)
    os.close(slave)


class ServoLog:
    """Group moves the driver wrote to our end of the pty."""

    def __init__(self, master):
        self.master, self.buffer, self.moves = master, b'', []

    def read(self, seconds):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            if select.select([self.master], [], [], 0.05)[0]:
                self.buffer += os.read(self.master, 4096)
                *lines, self.buffer = self.buffer.split(b'\r')
                # Q is the driver's heartbeat, not a move.
                self.moves += [decode_group_move(line).pulses for line in lines
                               if line and line != b'Q']
        return self.moves


def pulses_of(action, gait=None):
    return [{ch: round(us) for ch, us in p.items()} for p, _ in phases(CAL, action, gait)]


def drive(probe, action, seconds):
    pub = probe.node.create_publisher(Twist, 'cmd_vel', CMD_VEL_QOS)
    wait_for(lambda: pub.get_subscription_count() > 0, what='the driver on cmd_vel')
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        pub.publish(action_to_twist(action, 0.1, 0.8))
        time.sleep(0.05)
    return pub


def test_sonar_topics_match_the_sim(launch, tmp_path, probe):
    _, link = emulator(launch, tmp_path)
    launch('cr6_driver', 'driver', '-p', f'port:={link}')
    got = {t: probe.collect(Range, t, SONAR_QOS) for t in SONAR_TOPICS}
    wait_for(lambda: all(len(v) >= 5 for v in got.values()), what='Range from the driver')
    for topic, side in zip(SONAR_TOPICS, ('left', 'front', 'right'), strict=True):
        assert got[topic][0].header.frame_id == f'sonar_{side}_link'
        assert got[topic][0].max_range == pytest.approx(2.5)
        (info,) = probe.node.get_publishers_info_by_topic('/' + topic)
        assert info.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT


@pytest.mark.parametrize('action', list(Action))
def test_servo_commands_decode_back_to_the_actions_gait(launch, probe, pty, action):
    master, path = pty
    launch('cr6_driver', 'driver', '-p', f'port:={path}', '-p', 'phase_ms:=50')
    log = ServoLog(master)
    wait_for(lambda: log.read(0.1), what='the first (standing) move')
    drive(probe, action, 1.0)
    moves = log.read(0.2)
    cycle = pulses_of(action)
    start = next(i for i, m in enumerate(moves) if m == cycle[0])
    walked = moves[start:start + 8]
    assert walked == (cycle * 2)[:len(walked)] and len(walked) >= 4


def test_watchdog_stands_the_robot(launch, probe, pty):
    master, path = pty
    launch('cr6_driver', 'driver', '-p', f'port:={path}', '-p', 'phase_ms:=50',
           '-p', 'cmd_vel_timeout:=0.3')
    log = ServoLog(master)
    drive(probe, Action.FORWARD, 0.5)
    count = len(log.read(0.1))
    wait_for(lambda: log.read(0.1)[count:] and log.moves[-1] == pulses_of(None)[0],
             what='a standing move after cmd_vel stopped')


def test_e_stop_latches_until_released(launch, probe, pty):
    master, path = pty
    driver = launch('cr6_driver', 'driver', '-p', f'port:={path}', '-p', 'phase_ms:=50')
    log = ServoLog(master)
    stop = probe.node.create_publisher(Bool, 'e_stop', 10)
    wait_for(lambda: stop.get_subscription_count() > 0, what='the driver on e_stop')
    stop.publish(Bool(data=True))
    driver.wait_output('e-stop latched')
    count = len(log.read(0.1))
    drive(probe, Action.FORWARD, 0.6)
    assert all(m == pulses_of(None)[0] for m in log.read(0.2)[count:])
    stop.publish(Bool(data=False))
    driver.wait_output('e-stop released')
    count = len(log.moves)
    drive(probe, Action.FORWARD, 0.6)
    assert pulses_of(Action.FORWARD)[1] in log.read(0.2)[count:]


def test_reconnects_after_a_hang_up_and_sonar_resumes(launch, tmp_path, probe):
    emu, link = emulator(launch, tmp_path, '--hangup-after', 2, '--hangup-for', 1)
    driver = launch('cr6_driver', 'driver', '-p', f'port:={link}')
    fronts = probe.collect(Range, 'sonar/front', SONAR_QOS)
    emu.wait_output('hang-up')
    driver.wait_output(' down')
    driver.wait_output(f'port {link} open')  # the second time
    count = len(fronts)
    wait_for(lambda: len(fronts) > count + 5, what='sonar after the reconnect')
    assert driver.output().count('open') >= 2


def test_a_faulty_stream_is_counted_and_never_crashes_the_node(launch, tmp_path, probe):
    _, link = emulator(launch, tmp_path, '--garbage-every', 3, '--bad-checksum-every', 4,
                       '--fault-every', 5, '--rate', 40)
    driver = launch('cr6_driver', 'driver', '-p', f'port:={link}')
    diags = probe.collect(DiagnosticArray, '/diagnostics', 10)

    def dropped():
        if not diags:
            return None
        values = {kv.key: kv.value for kv in diags[-1].status[0].values}
        return int(values['dropped bad_checksum']) > 2 and int(values['dropped non_ascii']) > 2

    wait_for(dropped, what='dropped frames in /diagnostics')
    assert driver.popen.poll() is None


def test_a_trained_table_drives_the_emulated_robot_without_collisions(launch, tmp_path):
    # As the robot scripts run it (lib.sh, start_robot): its recipe's filter, the memory
    # on the driver's odometry, committed turns.
    emu, link = emulator(launch, tmp_path, '--rate', 20)
    launch('cr6_driver', 'driver', '-p', f'port:={link}', '-p', 'phase_ms:=40')
    learner = launch('fql_policy', 'learner', '--params-file', PARAMS / 'learner.yaml',
                     '--params-file', PARAMS / 'q_table.yaml', '-p', 'learning:=false',
                     '-p', "reset_service:=''", '-p', 'stamp_tolerance:=0.01',
                     '-p', 'sonar_hold_scans:=3', '-p', 'sonar_memory:=true',
                     '-p', 'commit_turns:=true',
                     '-p', 'steps_per_episode:=100', '-p', 'log_every:=1')
    learner.wait_output('episodes 3', timeout=60)  # 300 decisions on the robot
    moves = emu.output().count('moved ')
    assert 'contact ' not in emu.output()  # 'contact N at cell': a touch
    assert moves >= 10


def last_count(pattern, text):
    counts = re.findall(pattern, text, flags=re.M)
    return int(counts[-1]) if counts else 0


@pytest.mark.parametrize('memory', ['true', 'false'])
def test_contacts_the_learner_detects_are_the_contacts_the_body_made(launch, tmp_path, memory):
    """A table that only walks forward, on the robot's parameters: it walks into walls,
    losing echoes beside them (3 in 10), and backs off each time."""
    forward = tmp_path / 'forward.yaml'
    save_q_table(forward, np.tile([1.0, 0.0, 0.0], (27, 1)), fusion='fql', episodes=0, steps=0)
    emu, link = emulator(launch, tmp_path, '--rate', 20, '--map-family', 'rooms',
                         '--dropout', 0.3)  # many echoes lost near walls
    launch('cr6_driver', 'driver', '-p', f'port:={link}', '-p', 'phase_ms:=40')
    learner = launch('fql_policy', 'learner', '--params-file', PARAMS / 'learner.yaml',
                     '--params-file', forward, '-p', 'learning:=false',
                     '-p', "reset_service:=''", '-p', 'stamp_tolerance:=0.01',
                     '-p', 'sonar_hold_scans:=3', '-p', f'sonar_memory:={memory}',
                     '-p', 'steps_per_episode:=20', '-p', 'log_every:=1')

    def real():
        return last_count(r'^contact (\d+) at cell', emu.output())

    def detected():
        return last_count(r'contacts detected (\d+)', learner.output())

    wait_for(lambda: real() >= 3, timeout=120, what='three touches in the emulator')
    wait_for(lambda: detected() == real(), timeout=10,
             what=f'detected contacts (now {detected()}) equal to real ones ({real()})')


def test_the_emulator_walks_the_cr6_as_built_into_a_wall(launch, tmp_path):
    forward = tmp_path / 'forward.yaml'
    save_q_table(forward, np.tile([1.0, 0.0, 0.0], (27, 1)), fusion='fql', episodes=0, steps=0)
    emu, link = emulator(launch, tmp_path, '--rate', 20, '--world', 'shapes', '--map-family',
                         'rooms')
    launch('cr6_driver', 'driver', '-p', f'port:={link}', '-p', 'phase_ms:=40')
    launch('fql_policy', 'learner', '--params-file', PARAMS / 'learner.yaml',
           '--params-file', forward, '-p', 'learning:=false', '-p', "reset_service:=''",
           '-p', 'stamp_tolerance:=0.01', '-p', 'log_every:=1')
    wait_for(lambda: 'contact 1 at cell' in emu.output(), timeout=120,
             what='the footprint touching a wall')
    walked = re.findall(r'^moved to cell \S+ \S+ \(([-\d.]+), ([-\d.]+)\) m', emu.output(),
                        flags=re.M)
    assert len(walked) >= 5  # the gait's pushes moved the body among shapes


def test_shutdown_stands_the_robot_and_closes_the_port(launch, probe, pty):
    import signal

    master, path = pty
    driver = launch('cr6_driver', 'driver', '-p', f'port:={path}', '-p', 'phase_ms:=50')
    log = ServoLog(master)
    drive(probe, Action.TURN_LEFT, 0.5)
    assert log.read(0.1)[-1] != pulses_of(None)[0]  # still walking
    driver.signal(signal.SIGTERM)
    assert driver.wait() == 0
    assert log.read(0.3)[-1] == pulses_of(None)[0]


def test_a_board_that_stops_answering_q_is_reported(launch, tmp_path, probe):
    _, link = emulator(launch, tmp_path, '--mute-after', 3)
    driver = launch('cr6_driver', 'driver', '-p', f'port:={link}')
    diags = probe.collect(DiagnosticArray, '/diagnostics', 10)

    def board(d):
        return {kv.key: kv.value for kv in d.status[0].values}['servo board']

    wait_for(lambda: diags and board(diags[-1]) == 'answering', what='a board that answers')
    driver.wait_output('SSC-32 not answering Q', timeout=30)
    wait_for(lambda: board(diags[-1]) == 'not answering Q'
             and diags[-1].status[0].level == DiagnosticStatus.ERROR, what='an ERROR status')
    assert driver.popen.poll() is None


def values_of(diag):
    return {kv.key: kv.value for kv in diag.status[0].values}


def test_a_silent_sonar_on_a_shared_cable_leaves_the_board_answering(launch, tmp_path, probe):
    # Q replies used to wait in the line buffer for the next sonar newline. The sonar
    # speaks for 6 s: a driver that a loaded machine starts in 2-3 s still hears it.
    _, link = emulator(launch, tmp_path, '--sonar-silent-after', 6)
    driver = launch('cr6_driver', 'driver', '-p', f'port:={link}')
    diags = probe.collect(DiagnosticArray, '/diagnostics', 10)
    wait_for(lambda: diags and float(values_of(diags[-1])['scan rate (Hz)']) > 1.0,
             what='scans')
    # The rate comes from the clock: it falls to 0 with no new scan to prune it.
    wait_for(lambda: values_of(diags[-1])['scan rate (Hz)'] == '0.0', timeout=15,
             what='the scan rate falling to 0')
    last = diags[-1]
    assert values_of(last)['servo board'] == 'answering'
    assert last.status[0].level == DiagnosticStatus.WARN
    assert last.status[0].message == 'no sonar scans for 5 s'
    assert 'not answering' not in driver.output()


@pytest.mark.parametrize('swing', ['arc', 'lift'])
def test_a_new_walk_waits_for_the_gait_cycle_under_way(launch, probe, pty, swing):
    from cr6_driver.gait import GaitConfig

    master, path = pty
    launch('cr6_driver', 'driver', '-p', f'port:={path}', '-p', 'phase_ms:=500',
           '-p', 'cmd_vel_timeout:=5.0', '-p', f'swing:={swing}')
    log = ServoLog(master)
    pub = probe.node.create_publisher(Twist, 'cmd_vel', CMD_VEL_QOS)
    wait_for(lambda: pub.get_subscription_count() > 0, what='the driver on cmd_vel')
    gait = GaitConfig(swing=swing)
    forward, left = pulses_of(Action.FORWARD, gait), pulses_of(Action.TURN_LEFT, gait)
    assert len(forward) == {'arc': 4, 'lift': 6}[swing]
    pub.publish(action_to_twist(Action.FORWARD, 0.1, 0.8))
    wait_for(lambda: forward[0] in log.read(0.05), what='the first phase of forward')
    start = log.moves.index(forward[0])
    pub.publish(action_to_twist(Action.TURN_LEFT, 0.1, 0.8))  # mid-cycle: its phase 0
    wait_for(lambda: left[0] in log.read(0.05)[start:], what='the turn')
    turned = log.moves.index(left[0], start)
    assert log.moves[start:turned] == forward  # the cycle ended, then the turn began
    pub.publish(action_to_twist(None, 0.1, 0.8))  # a stop does not wait for the push
    wait_for(lambda: len(log.read(0.05)) > turned + 1, what='the move after the turn began')
    assert log.moves[turned + 1] == pulses_of(None, gait)[0]  # standing, not the turn's phase 1


def test_odometry_is_the_gait_it_sent(launch, tmp_path, probe):
    import math

    from nav_msgs.msg import Odometry

    from fql_sonar.ros.odometry import ODOM_QOS, read_pose

    _, link = emulator(launch, tmp_path)
    launch('cr6_driver', 'driver', '-p', f'port:={link}', '-p', 'phase_ms:=50')
    odom = probe.collect(Odometry, 'odom', ODOM_QOS)
    wait_for(lambda: odom, what='odometry with the sonar scans')
    assert (odom[0].header.frame_id, odom[0].child_frame_id) == ('odom', 'base_link')

    def settled(action, seconds):
        pub = drive(probe, action, seconds)
        pub.publish(Twist())  # stand: the pose stops where the last push left it
        count = len(odom)
        wait_for(lambda: len(odom) > count + 5, what='odometry after standing')
        return read_pose(odom[-1])

    # The unit tests hold the exact geometry; here, that what went over the wire is what
    # the pose says, give or take the pushes that start and stop a gait mid-cycle.
    x, y, yaw = settled(Action.FORWARD, 1.0)
    assert x >= 2 * 0.02 and abs(y) < 0.01 and abs(yaw) < 0.05, (x, y, yaw)
    x2, y2, yaw2 = settled(Action.TURN_LEFT, 1.0)
    assert math.degrees(yaw2 - yaw) >= 2 * 7.5 and math.hypot(x2 - x, y2 - y) < 0.01


@pytest.mark.parametrize('sig', ['SIGINT', 'SIGTERM'])
def test_the_emulator_takes_its_pty_link_with_it(launch, tmp_path, sig):
    import signal

    emu, link = emulator(launch, tmp_path)
    assert link.is_symlink()
    emu.signal(getattr(signal, sig))
    assert emu.wait() == 0
    assert not link.is_symlink(), 'a stale link would lead a driver to the next pty'


def test_the_physics_publishes_its_true_pose_and_the_driver_odometry_follows_it(
        launch, tmp_path, probe):
    import math

    from nav_msgs.msg import Odometry

    from fql_sonar.ros.odometry import ODOM_QOS, read_pose

    pytest.importorskip('mujoco')
    # A 9 m square hall as a ROS map (map_server: 254 free, 0 occupied) whose origin is
    # off the room's corner: the true pose is in the map's frame.
    pixels = np.full((180, 180), 254, dtype=np.uint8)
    pixels[[0, -1], :] = pixels[:, [0, -1]] = 0
    (tmp_path / 'hall.pgm').write_bytes(b'P5\n180 180\n255\n' + pixels.tobytes())
    room = tmp_path / 'hall.yaml'
    room.write_text('image: hall.pgm\nresolution: 0.05\norigin: [-1.0, -2.0, 0.0]\n'
                    'negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n')
    emu, link = emulator(launch, tmp_path, '--physics', 'mujoco', '--map', room,
                         '--true-pose', '--seed', 1)
    launch('cr6_driver', 'driver', '-p', f'port:={link}')
    true = probe.collect(Odometry, 'true_pose', ODOM_QOS)
    odom = probe.collect(Odometry, 'odom', ODOM_QOS)
    wait_for(lambda: true and odom, timeout=60, what='the true pose and the odometry')
    assert (true[0].header.frame_id, true[0].child_frame_id) == ('map', 'base_link')
    stood = re.search(r'standing at \(([-\d.]+), ([-\d.]+)\) m', emu.output())
    x0, y0, h0 = read_pose(true[-1])
    assert math.dist((x0, y0), (float(stood[1]) - 1.0, float(stood[2]) - 2.0)) < 0.03
    pub = drive(probe, Action.FORWARD, 6.0)
    pub.publish(Twist())
    count = len(true)
    wait_for(lambda: len(true) > count + 10, what='the true pose after standing')
    x, y, _ = read_pose(true[-1])
    ahead = ((x - x0) * math.cos(h0) + (y - y0) * math.sin(h0),
             -(x - x0) * math.sin(h0) + (y - y0) * math.cos(h0))  # in the start's frame
    ox, oy, _ = read_pose(odom[-1])
    assert 'contact' not in emu.output()
    assert ahead[0] > 0.3, ahead  # the physics' body walked
    assert math.dist(ahead, (ox, oy)) < 0.15 * ahead[0], (ahead, (ox, oy))
