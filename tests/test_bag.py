"""ros2 bag record | play | info as a user runs them: a recorded robot run holds what an
independent subscriber heard, plays back into the learner, and is the rosbag2 format."""

import os
import re
import signal
import subprocess
import time

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from helpers import PARAMS, ROOT, Probe, Proc, wait_for
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Range
from std_msgs.msg import String

from fql_sonar.ros.messages import CMD_VEL_QOS, SONAR_QOS, SONAR_TOPICS

rosbag2 = pytest.importorskip('rosbags.rosbag2')
typesys = pytest.importorskip('rosbags.typesys')
pytestmark = pytest.mark.ros
ROS2 = str(ROOT / 'ros2_ws' / 'bin' / 'ros2')
STORE = typesys.get_typestore(typesys.Stores.ROS2_JAZZY)
SONAR = tuple('/' + t for t in SONAR_TOPICS)
RECORDED = (*SONAR, '/cmd_vel', '/diagnostics')
BEST_EFFORT = QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT)
SECONDS = os.environ.get('FQL_BAG_SECONDS', '15')


def ros2(*args, timeout=30):
    return subprocess.run([ROS2, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def stamp(msg):
    return (msg.header.stamp.sec, msg.header.stamp.nanosec)


def bag_messages(path):
    """{topic: [deserialised message, ...]} in bag order, read with the library's reader."""
    out = {}
    with rosbag2.Reader(path) as reader:
        for conn, _, data in reader.messages():
            out.setdefault(conn.topic, []).append(STORE.deserialize_cdr(data, conn.msgtype))
    return out


@pytest.fixture(scope='module')
def recording(tmp_path_factory):
    """FQL_BAG_SECONDS (default 15) of run_emulated_robot.sh --record, and what a probe
    heard meanwhile."""
    tmp = tmp_path_factory.mktemp('bag')
    bag = tmp / 'run'
    log = tmp / 'script.log'
    with open(log, 'w') as out:
        script = subprocess.Popen(['bash', str(ROOT / 'ros2_ws' / 'run_emulated_robot.sh'),
                                   '--seconds', SECONDS, '--record', str(bag)], stdout=out,
                                  stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    probe = Probe()
    try:
        wait_for(lambda: all(f"Subscribed to topic '{t}'" in log.read_text()
                             for t in RECORDED), 30, 'the recorder on every topic')
        heard = {t: probe.collect(type_, t, qos) for t, type_, qos in
                 [*((t, Range, SONAR_QOS) for t in SONAR),
                  ('/cmd_vel', Twist, CMD_VEL_QOS), ('/diagnostics', DiagnosticArray,
                                                     BEST_EFFORT)]}
        wait_for(lambda: all(heard.values()), 20, 'the probe hearing every topic')
        hashes = {t: str(probe.node.get_publishers_info_by_topic(t)[0].topic_type_hash)
                  for t in RECORDED}
        assert script.wait(int(SECONDS) + 60) == 0, log.read_text()
    finally:
        if script.poll() is None:
            script.send_signal(signal.SIGINT)
            script.wait(20)
        probe.close()
    return bag, heard, hashes, log.read_text()


def test_the_bag_holds_every_message_the_probe_heard(recording):
    bag, heard, _, text = recording
    assert 'Wrote ' in text and 'Traceback' not in text
    stored = bag_messages(bag)
    for topic in (*SONAR, '/diagnostics'):
        assert len(heard[topic]) >= (100 if topic in SONAR else 5), topic
        missing = {stamp(m) for m in heard[topic]} - {stamp(m) for m in stored[topic]}
        assert not missing, f'{topic}: {len(missing)} heard but not recorded'
        print(f'{topic}: probe heard {len(heard[topic])}, bag holds {len(stored[topic])}')
    # The probe joined after the recorder and both outlived the nodes: its commands
    # are the last ones of the bag, in order.
    twist = [(m.linear.x, m.angular.z) for m in heard['/cmd_vel']]
    assert len(twist) >= 20
    assert [(m.linear.x, m.angular.z) for m in stored['/cmd_vel']][-len(twist):] == twist
    print(f"/cmd_vel: probe heard {len(twist)}, bag holds {len(stored['/cmd_vel'])}")


def test_the_metadata_is_rosbag2_version_9_as_jazzy_writes_it(recording):
    bag, _, hashes, _ = recording
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
    assert all((bag / f).is_file() for f in meta['relative_file_paths'])
    topics = {t['topic_metadata']['name']: t for t in meta['topics_with_message_count']}
    for topic in RECORDED:
        info = topics[topic]['topic_metadata']
        assert info['serialization_format'] == 'cdr'
        assert info['type_description_hash'] == hashes[topic], topic
    assert topics['/sonar/front']['topic_metadata']['offered_qos_profiles'][0][
        'reliability'] == 'best_effort'
    assert topics['/cmd_vel']['topic_metadata']['offered_qos_profiles'][0][
        'reliability'] == 'reliable'
    assert meta['message_count'] == sum(t['message_count'] for t in topics.values())


def test_info_prints_the_counts_the_reader_finds(recording):
    bag = recording[0]
    out = ros2('bag', 'info', bag)
    assert out.returncode == 0, out.stderr
    printed = {m[1]: int(m[2]) for m in
               re.finditer(r'Topic: (\S+) \| Type: \S+ \| Count: (\d+)', out.stdout)}
    counted = {t: len(v) for t, v in bag_messages(bag).items()}
    assert printed == {t: counted.get(t, 0) for t in printed}
    assert set(RECORDED) <= set(printed)
    assert 'Storage id:        mcap' in out.stdout


def test_playing_the_sonar_into_a_learner_gets_commands(recording, launch):
    bag = recording[0]
    learner = launch('fql_policy', 'learner', '--params-file', PARAMS / 'learner.yaml',
                     '--params-file', PARAMS / 'q_table.yaml', '-p', 'learning:=false',
                     '-p', "reset_service:=''", '-p', 'stamp_tolerance:=0.01')
    learner.wait_output('running (no learning)')
    probe = Probe()
    try:
        got = probe.collect(Twist, '/cmd_vel', CMD_VEL_QOS)
        wait_for(lambda: probe.node.count_publishers('/cmd_vel') >= 1, what='the learner')
        out = ros2('bag', 'play', bag, '--topics', *SONAR, timeout=60)
        assert out.returncode == 0, out.stderr
        # Only the learner publishes /cmd_vel here: the bag's own commands stay in the bag.
        # Stops would say it read nothing; how much the table walks depends on the
        # recorded run (8-20 walks in 80-90 commands).
        moves = [m for m in got if m.linear.x > 0 or m.angular.z != 0]
        walks = [m for m in moves if m.linear.x > 0]
        assert len(moves) >= 10 and walks, f'{len(got)} commands, {len(moves)} moving, ' \
            f'{len(walks)} walking'
    finally:
        probe.close()


def write_chatter(path, times_s):
    with rosbag2.Writer(path, version=9, storage_plugin=rosbag2.StoragePlugin.MCAP) as w:
        c = w.add_connection('/chatter', 'std_msgs/msg/String', typestore=STORE)
        for k, t in enumerate(times_s):
            msg = STORE.types['std_msgs/msg/String'](f'm{k}')
            w.write(c, int(1e18 + t * 1e9), STORE.serialize_cdr(msg, 'std_msgs/msg/String'))


def test_play_keeps_the_recorded_spacing_scaled_by_rate(tmp_path, probe):
    times = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
    write_chatter(tmp_path / 'bag', times)
    arrivals = []
    probe.node.create_subscription(String, '/chatter',
                                   lambda m: arrivals.append((m.data, time.monotonic())), 10)
    # The delay is discovery's: on a slow machine 1.5 s missed the first messages one run
    # in two, and 3 s once in five fresh-clone runs.
    out = ros2('bag', 'play', tmp_path / 'bag', '--rate', '2', '--delay', '6.0')
    assert out.returncode == 0, out.stderr
    wait_for(lambda: len(arrivals) == len(times), 5, 'every message')
    assert [a[0] for a in arrivals] == [f'm{k}' for k in range(len(times))]
    t0 = arrivals[0][1]
    for (_, t), due in zip(arrivals, times, strict=True):
        assert t - t0 >= due / 2 - 0.02  # never early; late is the machine's load
    assert arrivals[-1][1] - t0 < 0.8  # half of the recorded 1 s, not all of it


def test_a_recorder_stopped_by_sigterm_still_writes_its_bag(tmp_path, probe):
    rec = Proc([ROS2, 'bag', 'record', '/chatter', '-o', str(tmp_path / 'out')],
               tmp_path / 'rec.log')
    pub = probe.node.create_publisher(String, '/chatter', 10)
    rec.wait_output("Subscribed to topic '/chatter'")
    wait_for(lambda: pub.get_subscription_count() >= 1, what='the recorder matched')
    for k in range(20):
        pub.publish(String(data=f'm{k}'))
        time.sleep(0.02)
    rec.signal(signal.SIGTERM)
    assert rec.wait(10) == 0, rec.output()
    rec.stop()
    assert [m.data for m in bag_messages(tmp_path / 'out')['/chatter']] == [
        f'm{k}' for k in range(20)]


@pytest.mark.parametrize('args, message', [
    (('bag', 'info', '/nonexistent'), "Could not open '/nonexistent' as a rosbag2 bag"),
    (('bag', 'record'), 'Need to specify either topics to record or -a/--all'),
    (('bag', 'record', '-a', '-o', str(ROOT)), 'already exists'),
    (('bag', 'play', str(ROOT), '--rate', '0'), 'rate must be > 0'),
])
def test_bad_input_is_a_clear_error(args, message):
    out = ros2(*args)
    assert out.returncode == 1 and message in out.stderr and 'Traceback' not in out.stderr
