"""The learner under bad input, over real DDS: bad Range fields, tables that cannot
run the robot, tables it must not overwrite, and namespaced graphs."""

import math
import os
import re
import time

import numpy as np
import pytest
import yaml
from geometry_msgs.msg import PoseStamped, Twist
from helpers import PARAMS, answered, front_rule_table, wait_for
from sensor_msgs.msg import Range
from std_srvs.srv import Trigger

from fql_policy.qtable import load_q_table, save_q_table
from fql_sonar.ros.messages import CMD_VEL_QOS, SONAR_QOS, SONAR_TOPICS, scan_ranges

pytestmark = pytest.mark.ros
SIM = ('--params-file', PARAMS / 'sim.yaml')
LEARNER = ('--params-file', PARAMS / 'learner.yaml')
ROBOT = (*LEARNER, '-p', "reset_service:=''", '-p', 'autosave_steps:=0')


def moving(t):
    return t.linear.x != 0.0 or t.angular.z != 0.0


@pytest.mark.parametrize(('sensor', 'field', 'value', 'message'), [
    (1, 'min_range', 3.0, 'range limits must satisfy 0 <= min_range < max_range, got 3.0 and'),
    (0, 'min_range', math.nan, 'min_range is nan'),
    (2, 'max_range', math.inf, 'max_range is inf'),
    (1, 'range', -0.5, 'range is -0.5: a distance cannot be negative'),
])
def test_a_bad_range_field_is_dropped_the_robot_stops_and_the_learner_lives(
        launch, probe, tmp_path, sensor, field, value, message):
    learner = launch('fql_policy', 'learner', *ROBOT, '-p', f'save_path:={tmp_path}/q.yaml')
    cmds = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    pubs = [probe.node.create_publisher(Range, t, SONAR_QOS) for t in SONAR_TOPICS]
    wait_for(lambda: all(p.get_subscription_count() for p in pubs), what='the learner')

    def answer(bad, move):
        count = len(cmds)

        def answered():
            msgs = scan_ranges(probe.node.get_clock().now().to_msg(), [2.0] * 3, 0.02, 2.5)
            if bad:
                setattr(msgs[sensor], field, value)
            for pub, msg in zip(pubs, msgs, strict=True):
                pub.publish(msg)
            return any(moving(c) == move for c in cmds[count:])

        wait_for(answered, what=f'{"a move" if move else "a stop"}')

    answer(bad=False, move=True)
    answer(bad=True, move=False)
    learner.wait_output(f'dropped a Range on {SONAR_TOPICS[sensor]}: {message}')
    answer(bad=False, move=True)  # good input after bad: back to work
    assert learner.popen.poll() is None and 'Traceback' not in learner.output()


def test_an_active_threshold_above_every_state_still_runs(launch, tmp_path):
    launch('fql_sim', 'sim', *SIM)
    learner = launch('fql_policy', 'learner', *LEARNER, '-p', 'active_threshold:=0.5',
                     '-p', 'max_episodes:=5', '-p', f'save_path:={tmp_path}/q.yaml')
    assert learner.wait(60) == 0, learner.output()
    assert 'episodes 5' in learner.output()


def table_doc(**changes):
    params = {'q_table': [1.0] * 81, 'q_table_shape': [27, 3],
              'actions': ['forward', 'turn_left', 'turn_right'],
              'membership_centres_cm': [0.0, 125.0, 250.0], 'membership_spread': 1500.0,
              'fusion': 'fql', 'episodes': 3, 'steps': 30}
    for key, value in changes.items():
        if value is None:
            del params[key]
        else:
            params[key] = value
    return {'learner': {'ros__parameters': params}}


REFUSED = {
    'no table at all': (None, 'learning:=false runs a trained table, and none was loaded'),
    'an empty file': ('', 'learning:=false runs a trained table, and none was loaded'),
    'another node name': (
        yaml.safe_dump({'driver': table_doc()['learner']}),
        'holds a table for node "driver", but this node is "/learner"'),
    'no model keys': (
        yaml.safe_dump(table_doc(q_table_shape=None, actions=None, membership_centres_cm=None,
                                 membership_spread=None)), 'missing q_table_shape'),
    'no counts (cut short)': (yaml.safe_dump(table_doc(episodes=None, steps=None)),
                              'missing episodes, steps: not a complete Q-table file'),
    'strings': (yaml.safe_dump(table_doc(q_table=['a'] * 81)),
                "parameters: q_table: Trying to set parameter 'q_table'"),
    'integers': (yaml.safe_dump(table_doc(q_table=[1] * 81)), 'INTEGER_ARRAY'),
    'a python object': ("learner:\n  ros__parameters:\n    q_table: "
                        "!!python/object:os.system ['echo hi']\n",
                        'could not determine a constructor for the tag'),
}


@pytest.mark.parametrize('case', list(REFUSED))
def test_deploy_mode_refuses_a_table_that_cannot_run_the_robot(launch, tmp_path, case):
    text, message = REFUSED[case]
    args = ['-p', 'learning:=false']
    if text is not None:
        path = tmp_path / 'q.yaml'
        path.write_text(text)
        args = ['--params-file', path, *args]
    learner = launch('fql_policy', 'learner', *LEARNER, *args)
    assert learner.wait(30) == 2, learner.output()
    assert message in learner.output() and 'Traceback' not in learner.output()


def test_learning_keeps_a_copy_of_a_table_it_did_not_load(launch, tmp_path):
    out = tmp_path / 'q.yaml'
    save_q_table(out, np.full((27, 3), 5.0), fusion='fql', episodes=77, steps=7700)
    launch('fql_sim', 'sim', *SIM)
    first = launch('fql_policy', 'learner', *LEARNER, '-p', f'save_path:={out}',
                   '-p', 'max_episodes:=2', log='first')
    assert first.wait(60) == 0
    backup = tmp_path / 'q.yaml.bak'
    assert load_q_table(backup)[1]['episodes'] == 77  # the trained table survives
    assert load_q_table(out)[1]['episodes'] == 2
    first.wait_output(f'kept a copy as {backup}')
    backup.unlink()
    again = launch('fql_policy', 'learner', *LEARNER, '--params-file', out,
                   '-p', f'save_path:={out}', '-p', 'max_episodes:=2', log='again')
    assert again.wait(60) == 0
    assert not backup.exists()  # loaded from save_path: training on, no copy needed
    assert load_q_table(out)[1]['episodes'] == 4  # the counts go on


def test_two_namespaced_pairs_each_reset_their_own_sim(launch, probe):
    root_poses = probe.collect(PoseStamped, '/sim/pose', 10)
    launch('fql_sim', 'sim', *SIM, log='root')
    reset = probe.node.create_client(Trigger, '/sim/reset')
    assert reset.wait_for_service(20)
    calls = []  # each of our resets makes the root sim publish one new pose

    def reset_until_heard():
        calls.append(reset.call_async(Trigger.Request()))
        return wait_for(calls[-1].done, what='our reset') and root_poses

    wait_for(reset_until_heard, what='a pose from the root sim')
    learners = []
    for ns in ('r1', 'r2'):
        launch('fql_sim', 'sim', *SIM, '-r', f'__ns:=/{ns}', log=ns)
        learners.append(launch('fql_policy', 'learner', *LEARNER, '-r', f'__ns:=/{ns}',
                               '-p', 'max_episodes:=20', '-p', f'save_path:=q_{ns}.yaml', log=ns))
    for learner in learners:
        assert learner.wait(90) == 0, learner.output()
        assert 'episodes 20' in learner.output()
    # An unanswered scan is resent with its pose: count steps (stamps), not messages.
    stamps = {(p.header.stamp.sec, p.header.stamp.nanosec) for p in root_poses}
    assert len(stamps) <= len(calls) + 1  # + the start's: nobody else reset the root sim


def front_answers(probe):
    """answer(front): send a scan with this front reading (2 m to the sides) until the
    learner answers; returns the answer's kind."""
    cmds = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    pubs = [probe.node.create_publisher(Range, t, SONAR_QOS) for t in SONAR_TOPICS]
    wait_for(lambda: all(p.get_subscription_count() for p in pubs), what='the learner')

    def answer(front):
        def send():
            msgs = scan_ranges(probe.node.get_clock().now().to_msg(), [2.0, front, 2.0], 0.02,
                               2.5)
            for pub, msg in zip(pubs, msgs, strict=True):
                pub.publish(msg)
        return answered(cmds, send)
    return answer


def test_the_sonar_filter_holds_a_lost_echo_after_a_near_reading(launch, probe, tmp_path):
    learner = launch('fql_policy', 'learner', *ROBOT, '--params-file', front_rule_table(tmp_path),
                     '-p', 'learning:=false', '-p', 'sonar_hold_scans:=2')
    answer = front_answers(probe)
    wait_for(lambda: answer(0.3) == 'turn', what='the learner turning at a near wall')
    answers = [answer(math.inf) for _ in range(4)]
    assert answers == ['turn', 'turn', 'forward', 'forward'], learner.output()


@pytest.mark.parametrize('contact_below, detected', [(0.1, True), (0.0, False)])
def test_a_collision_is_seen_when_the_contact_echo_is_lost(launch, tmp_path, contact_below,
                                                            detected):
    # Every contact reads +inf (no echo); only the filter's contact rule can tell.
    sim = launch('fql_sim', 'sim', *SIM, '-p', 'contact_loss:=1.0')
    learner = launch('fql_policy', 'learner', *LEARNER, '-p', f'save_path:={tmp_path}/q.yaml',
                     '-p', f'sonar_contact_below_m:={contact_below}', '-p', 'max_episodes:=3',
                     '-p', 'steps_per_episode:=60', '-p', 'log_every:=1')
    assert learner.wait(60) == 0, learner.output()
    assert 'collision at cell' in sim.output()  # the robot did walk into walls
    rates = [float(line.split('collision rate ')[1].split()[0])
             for line in learner.output().splitlines() if 'collision rate' in line]
    assert (rates[-1] > 0) == detected, learner.output()


def test_on_the_robot_a_lost_echo_by_a_wall_is_not_contact_and_a_touch_is(launch, probe,
                                                                         tmp_path):
    # The robot's learner.yaml and hold filter, a table that only walks: a recovery turn
    # is what a detected contact looks like.
    table = tmp_path / 'forward.yaml'
    save_q_table(table, np.tile([1.0, 0.0, 0.0], (27, 1)), fusion='fql', episodes=1, steps=1)
    learner = launch('fql_policy', 'learner', *ROBOT, '--params-file', table,
                     '-p', 'learning:=false', '-p', 'sonar_hold_scans:=3', '-p', 'log_every:=1',
                     '-p', 'steps_per_episode:=3')
    answer = front_answers(probe)
    # Walking 8 cm from a wall, the echo lost: a stride short of it, or off its side.
    assert [answer(f) for f in (0.08, 0.08, math.inf, math.inf, 0.08)] == ['forward'] * 5
    assert answer(0.0) == 'turn'  # a touch reads 0: contact, and the turn away
    learner.wait_output('contacts detected 1')
    assert 'contacts detected 2' not in learner.output()


def test_a_resent_scan_is_answered_again_only_when_the_answer_was_lost(launch, probe, tmp_path):
    # The reset service stands for the lockstep sim, the only source that resends.
    probe.node.create_service(Trigger, 'sim/reset', lambda req, res: res)
    launch('fql_policy', 'learner', *LEARNER, '--params-file', front_rule_table(tmp_path),
           '-p', 'learning:=false', '-p', 'autosave_steps:=0')
    cmds = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    pubs = [probe.node.create_publisher(Range, t, SONAR_QOS) for t in SONAR_TOPICS]
    wait_for(lambda: all(p.get_subscription_count() for p in pubs), what='the learner')
    wait_for(lambda: probe.node.count_clients('sim/reset'), what="the learner's reset client")

    def forwards():
        return sum(c.linear.x > 0 for c in cmds)

    def send(stamp, front):
        for pub, msg in zip(pubs, scan_ranges(stamp, [2.0, front, 2.0], 0.02, 2.5), strict=True):
            pub.publish(msg)

    first = probe.node.get_clock().now().to_msg()
    # Until it is heard (a best-effort scan right after matching may be dropped); the
    # copies sent while the answer travels are resends inside the guard.
    wait_for(lambda: (send(first, 2.0), forwards())[1], what='an answer to the first scan')
    count = forwards()
    send(first, 2.0)  # the resend crossed our answer: the sim has it, do not step it twice
    time.sleep(0.3)  # past the guard: a resend now means the answer was lost
    send(first, 2.0)
    # Answered before the next scan goes out: sent back to back, their readings can
    # interleave in the learner's three queues and make neither a whole scan.
    wait_for(lambda: forwards() >= count + 1, what='the answer to the late resend')
    send(probe.node.get_clock().now().to_msg(), 0.3)  # a new scan, with a near front: a turn
    wait_for(lambda: any(c.angular.z > 0 for c in cmds), what='the answer to the new scan')
    assert forwards() == count + 1, cmds  # answered in order: every repeat came before


def test_a_clock_that_does_not_advance_stops_the_robot(launch, probe, tmp_path):
    # use_sim_time with no /clock: every scan has stamp 0. Nothing resends on the robot,
    # so a repeated stamp is a frozen clock, not a lost answer, whatever the wall does.
    learner = launch('fql_policy', 'learner', *ROBOT, '--params-file', front_rule_table(tmp_path),
                     '-p', 'learning:=false')
    cmds = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    pubs = [probe.node.create_publisher(Range, t, SONAR_QOS) for t in SONAR_TOPICS]
    wait_for(lambda: all(p.get_subscription_count() for p in pubs), what='the learner')

    def send(stamp, front):
        for pub, msg in zip(pubs, scan_ranges(stamp, [2.0, front, 2.0], 0.02, 2.5), strict=True):
            pub.publish(msg)

    frozen = probe.node.get_clock().now().to_msg()
    wait_for(lambda: (send(frozen, 2.0), any(c.linear.x > 0 for c in cmds))[1],
             what='a forward step on the first scan')
    first_stop = len(cmds)
    for _ in range(30):  # a wall 3 cm ahead, the clock frozen
        answered(cmds, lambda: send(frozen, 0.03))
    assert not any(moving(c) for c in cmds[first_stop:]), cmds[first_stop:]
    learner.wait_output('does not advance')
    assert learner.output().count('does not advance') == 1, learner.output()
    send(probe.node.get_clock().now().to_msg(), 2.0)  # the clock advances again
    wait_for(lambda: cmds[-1].linear.x > 0, what='a forward step once stamps advance')


@pytest.mark.parametrize(('memory', 'odometry', 'walks'), [
    (False, True, True),  # the hold filter alone: its 3 scans run out, and it walks
    (True, True, False),  # the memory keeps the wall in the front sector
    (True, False, True),  # no odometry: the memory is off, as the log says
])
def test_a_wall_that_the_heading_made_silent(launch, probe, tmp_path, memory, odometry, walks):
    from nav_msgs.msg import Odometry

    from fql_sonar.ros.odometry import ODOM_QOS, odometry_message

    learner = launch('fql_policy', 'learner', *ROBOT, '--params-file', front_rule_table(tmp_path),
                     '-p', 'learning:=false', '-p', 'sonar_hold_scans:=3',
                     '-p', f'sonar_memory:={str(memory).lower()}')
    cmds = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    pubs = [probe.node.create_publisher(Range, t, SONAR_QOS) for t in SONAR_TOPICS]
    odom = probe.node.create_publisher(Odometry, 'odom', ODOM_QOS)
    wait_for(lambda: all(p.get_subscription_count() for p in pubs), what='the learner')
    if memory and odometry:
        def heard():
            odom.publish(odometry_message(probe.node.get_clock().now().to_msg(), 1.0, 1.0, 0.0))
            return 'the sonar memory is on' in learner.output()

        wait_for(heard, what='the learner hearing odometry')

    def answer(front, yaw_deg):
        def send():  # a new scan each time
            stamp = probe.node.get_clock().now().to_msg()
            if odometry:
                odom.publish(odometry_message(stamp, 1.0, 1.0, math.radians(yaw_deg)))
            for pub, msg in zip(pubs, scan_ranges(stamp, [2.0, front, 2.0], 0.02, 2.5),
                                strict=True):
                pub.publish(msg)
        return answered(cmds, send)

    # Head-on, the wall 30 cm ahead echoes; 10 degrees off, it sends the ping away, and
    # stays silent for as long as the heading lasts.
    wait_for(lambda: answer(0.3, 0.0) == 'turn', what='a turn at the heard wall')
    answers = [answer(math.inf, 10.0) for _ in range(6)]
    assert ('forward' in answers) == walks, (answers, learner.output())
    assert ('no odometry on odom' in learner.output()) == (memory and not odometry)
    assert 'odometry stamps lag' not in learner.output()  # none came: nothing lags


def test_a_scan_that_comes_late_after_its_pose_keeps_the_pose(launch, probe, tmp_path):
    # A sim's first scan is lost before the learner matched and resent later, with its
    # stamp; its pose came on time. Judged by when it came, the pose would be stale by
    # then, and a training run's first step would differ from the next run's.
    from nav_msgs.msg import Odometry

    from fql_sonar.ros.odometry import ODOM_QOS, odometry_message

    learner = launch('fql_policy', 'learner', *ROBOT, '--params-file', front_rule_table(tmp_path),
                     '-p', 'learning:=false', '-p', 'sonar_memory:=true')
    cmds = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    pubs = [probe.node.create_publisher(Range, t, SONAR_QOS) for t in SONAR_TOPICS]
    odom = probe.node.create_publisher(Odometry, 'odom', ODOM_QOS)
    wait_for(lambda: all(p.get_subscription_count() for p in pubs)
             and odom.get_subscription_count(), what="the learner's sonar and odom readers")
    stamp = probe.node.get_clock().now().to_msg()
    odom.publish(odometry_message(stamp, 1.0, 1.0, 0.0))
    learner.wait_output('odometry on odom')
    time.sleep(0.7)  # the resend comes after odom_timeout (0.5 s)

    def send():
        for pub, msg in zip(pubs, scan_ranges(stamp, [2.0, 2.0, 2.0], 0.02, 2.5), strict=True):
            pub.publish(msg)

    answered(cmds, send)
    assert 'no odometry on odom' not in learner.output(), learner.output()


def test_a_decision_that_waited_for_its_pose_counts_the_wait(launch, probe, tmp_path):
    # With the memory on and no odometry yet, the first scan waits odom_timeout (0.5 s)
    # for its pose before the watchdog decides without one: the robot waited that long.
    learner = launch('fql_policy', 'learner', *ROBOT, '--params-file', front_rule_table(tmp_path),
                     '-p', 'learning:=false', '-p', 'sonar_memory:=true',
                     '-p', 'steps_per_episode:=2', '-p', 'log_every:=1')
    cmds = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    pubs = [probe.node.create_publisher(Range, t, SONAR_QOS) for t in SONAR_TOPICS]
    wait_for(lambda: all(p.get_subscription_count() for p in pubs), what='the learner')

    def send():
        stamp = probe.node.get_clock().now().to_msg()
        for pub, msg in zip(pubs, scan_ranges(stamp, [2.0, 2.0, 2.0], 0.02, 2.5), strict=True):
            pub.publish(msg)

    for _ in range(3):  # resent only after 2 s: a second scan would end the wait
        answered(cmds, send, every=2.0)
    learner.wait_output('decision p50')
    p99 = float(re.search(r'decision p50 \S+ ms p99 (\S+) ms', learner.output()).group(1))
    assert p99 > 500, learner.output()


def test_a_second_learner_on_the_same_save_path_is_refused(launch, tmp_path):
    out = tmp_path / 'q.yaml'
    first = launch('fql_policy', 'learner', *ROBOT, '-p', f'save_path:={out}')
    first.wait_output('learning with fusion')
    second = launch('fql_policy', 'learner', *ROBOT, '-p', f'save_path:={out}',
                    '-r', '__ns:=/r2')
    assert second.wait() == 2, second.output()
    assert f'save_path of process {first.popen.pid}, which is running' in second.output()
    assert first.popen.poll() is None


def test_a_huge_table_file_is_refused_before_it_is_parsed(launch, tmp_path):
    path = tmp_path / 'q.yaml'
    values = ', '.join(['1.0'] * 400_000)  # rcl's parser took over 100 s on this, deaf to ^C
    path.write_text(f'learner:\n  ros__parameters:\n    q_table: [{values}]\n')
    learner = launch('fql_policy', 'learner', *LEARNER, '--params-file', path,
                     '-p', 'learning:=false')
    assert learner.wait(20) == 2
    (line,) = learner.output().strip().splitlines()
    assert line.startswith(f'learner: {path} is ') and 'bytes, more than' in line


@pytest.mark.parametrize('content', ['learner:\n  ros__parameters:\n    q_table: [1.0, 2.',
                                     '\x00\x01\x02binary'])
def test_a_file_rcl_cannot_parse_exits_2_with_one_line(launch, tmp_path, content):
    path = tmp_path / 'q.yaml'
    path.write_text(content)
    learner = launch('fql_policy', 'learner', *LEARNER, '--params-file', path)
    assert learner.wait(20) == 2
    (line,) = learner.output().strip().splitlines()
    assert line.startswith(f'learner: cannot read params file {path}: ')


def test_a_device_given_as_a_params_file_is_refused_without_reading_it(launch):
    learner = launch('fql_policy', 'learner', *LEARNER, '--params-file', '/dev/zero')
    assert learner.wait(20) == 2
    assert learner.output().strip() == 'learner: params file /dev/zero is not a file'


@pytest.mark.parametrize(('where', 'message'), [
    ('folder', 'is a folder: name a file in it'),
    ('/proc/fql/q.yaml', 'cannot be written'),
])
def test_a_save_path_that_cannot_be_saved_to_is_refused_at_start(launch, tmp_path, where,
                                                                  message):
    path = tmp_path if where == 'folder' else where
    learner = launch('fql_policy', 'learner', *ROBOT, '-p', f'save_path:={path}')
    assert learner.wait() == 2
    (line,) = learner.output().strip().splitlines()
    assert line.startswith(f'learner: save_path {path}') and message in line


def test_a_save_that_fails_at_exit_keeps_the_table_and_says_where(launch, tmp_path):
    import shutil
    import signal

    folder = tmp_path / 'd'
    learner = launch('fql_policy', 'learner', *ROBOT, '-p', f'save_path:={folder}/q.yaml')
    learner.wait_output('learning with fusion')
    shutil.rmtree(folder)
    folder.write_text('a file where the folder was')  # no save can go there now
    learner.signal(signal.SIGINT)
    assert learner.wait() == 0, learner.output()
    safe = learner.output().split('the learned table is in ')[1].split()[0]
    try:
        q, meta = load_q_table(safe)
        assert q.shape == (27, 3) and meta['fusion'] == 'fql'
    finally:
        os.unlink(safe)


def test_a_flood_of_bad_ranges_stops_the_robot_without_a_stop_for_each(launch, probe, tmp_path):
    launch('fql_policy', 'learner', *ROBOT, '-p', f'save_path:={tmp_path}/q.yaml')
    cmds = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    pubs = [probe.node.create_publisher(Range, t, SONAR_QOS) for t in SONAR_TOPICS]
    wait_for(lambda: all(p.get_subscription_count() for p in pubs), what='the learner')
    started = time.monotonic()
    bad = scan_ranges(probe.node.get_clock().now().to_msg(), [2.0] * 3, 0.02, 2.5)[1]
    bad.min_range = math.nan

    def flood():  # again until heard: right after matching, best effort may drop it all
        for _ in range(500):
            pubs[1].publish(bad)
        return cmds

    def good():  # answered after every bad message before it
        for pub, msg in zip(pubs, scan_ranges(probe.node.get_clock().now().to_msg(),
                                              [2.0] * 3, 0.02, 2.5), strict=True):
            pub.publish(msg)

    wait_for(flood, what='a stop')
    assert answered(cmds, good) != 'stop'  # a valid scan: an action
    elapsed = time.monotonic() - started
    stops = [c for c in cmds if not moving(c)]
    assert 1 <= len(stops) <= 2 + elapsed / 0.5, (len(stops), elapsed)


def test_a_learner_that_hears_two_robots_says_so(launch, tmp_path):
    sims = [launch('fql_sim', 'sim', *SIM, '-p', 'mode:=realtime', '-r', f'__node:={name}',
                   log=name) for name in ('robot_a', 'robot_b')]
    learner = launch('fql_policy', 'learner', *ROBOT, '-p', f'save_path:={tmp_path}/q.yaml')
    try:
        learner.wait_output('2 publishers on /sonar/front (/robot_a, /robot_b): two robots', 60)
    except AssertionError as err:  # it failed once in some thirty runs: say what ran
        logs = '\n'.join(f'--- {p.log_path.name}:\n{p.output()[-3000:]}'
                         for p in (*sims, learner))
        raise AssertionError(f'{err}\n{logs}') from None


def test_one_sim_is_not_two(launch, tmp_path):
    launch('fql_sim', 'sim', *SIM)
    learner = launch('fql_policy', 'learner', *LEARNER, '-p', f'save_path:={tmp_path}/q.yaml')
    learner.wait_output('episodes 10', 60)
    time.sleep(4.5)  # two checks of the publishers (every 2 s) have run: nothing to wait for
    assert 'publishers on' not in learner.output()


def test_a_table_run_unlike_its_recipe_is_named_setting_by_setting(launch):
    # The shipped table learned in hc_sr04 sonar, continuous motion, hold filter 3; this
    # sim is the paper's (ideal, grid) and the learner has no filter.
    launch('fql_sim', 'sim', *SIM)
    learner = launch('fql_policy', 'learner', *LEARNER, '--params-file', PARAMS / 'q_table.yaml',
                     '-p', 'learning:=false', '-p', 'sonar_hold_scans:=0')
    learner.wait_output("this table was trained unlike where it runs: sonar_preset 'hc_sr04' "
                        "(here 'ideal'), motion 'continuous' (here 'grid'), sonar_hold_scans 3 "
                        "(here 0)", 60)


def test_a_table_run_on_the_robot_it_was_trained_for_says_nothing(launch, tmp_path):
    learner = launch('fql_policy', 'learner', *ROBOT, '--params-file', PARAMS / 'q_table.yaml',
                     '-p', 'learning:=false', '-p', 'sonar_hold_scans:=3')
    learner.wait_output('running (no learning)')
    assert 'trained unlike' not in learner.output()


def test_a_table_runs_as_its_file_says_and_a_part_turned_off_is_named(launch):
    # The shipped table's run map: the sonar memory, committed turns and roaming.
    table = ('--params-file', PARAMS / 'q_table.yaml', '-p', 'learning:=false')
    learner = launch('fql_policy', 'learner', *ROBOT, *table)
    learner.wait_output('q_table.yaml, with sonar_memory, commit_turns, roam')
    assert 'turns off' not in learner.output()
    bare = launch('fql_policy', 'learner', *ROBOT, *table, '-p', 'sonar_memory:=false',
                  '-p', 'roam:=false', log='bare')
    bare.wait_output('sonar_memory:=false, roam:=false turns off what the table runs with')
    assert 'q_table.yaml, with commit_turns\n' in bare.output()


def test_the_table_for_the_robot_as_built_runs_with_looks_unless_turned_off(launch):
    table = ('--params-file', PARAMS / 'q_table_shapes.yaml', '-p', 'learning:=false')
    learner = launch('fql_policy', 'learner', *ROBOT, *table)
    learner.wait_output('q_table_shapes.yaml, with sonar_memory, commit_turns, look')
    bare = launch('fql_policy', 'learner', *ROBOT, *table, '-p', 'look:=false', log='bare')
    bare.wait_output('look:=false turns off what the table runs with')
    assert 'q_table_shapes.yaml, with sonar_memory, commit_turns\n' in bare.output()
    assert 'ignored' not in learner.output() + bare.output()


def test_a_table_runs_with_its_recipes_filter_and_memory_unless_given(
        launch, probe, tmp_path):
    from rclpy.parameter import parameter_value_to_python
    from rclpy.parameter_client import AsyncParameterClient

    q, meta = load_q_table(PARAMS / 'q_table_shapes.yaml')
    table = tmp_path / 'remembering.yaml'  # as `train_batch --memory --memory-path 0.45` writes
    save_q_table(table, q, fusion=meta['fusion'], episodes=1, steps=1, run=meta['run'],
                 recipe={**meta['recipe'], 'sonar_memory': True, 'memory_path_m': 0.45})

    def held(*given, log, says=None):
        learner = launch('fql_policy', 'learner', *ROBOT, '--params-file', table, *given,
                         log=log)
        learner.wait_output(' with fusion ')  # up: the one that answers is this one
        if says:
            learner.wait_output(says)
        client = AsyncParameterClient(probe.node, 'learner')
        assert client.wait_for_services(20), f"the {log} learner's parameter services"
        future = client.get_parameters(['memory_path_m', 'sonar_hold_scans'])
        wait_for(future.done, what=f"the {log} learner's memory_path_m")
        learner.stop()  # one learner at a time answers for /learner
        return [parameter_value_to_python(v) for v in future.result().values]

    assert held('-p', 'learning:=false', log='running',
                says="the input as the table's recipe records it: sonar_hold_scans 3, "
                "memory_path_m 0.45") == [0.45, 3]
    assert held('-p', 'learning:=false', '-p', 'memory_path_m:=0.2', '-p',
                'sonar_hold_scans:=1', log='given') == [0.2, 1]
    # Learning from it, the filter and the memory are whatever this run sets: the defaults.
    assert held('-p', 'sonar_memory:=true', log='learning') == [0.0, 0]
    # The shipped table's recipe records the memory's defaults: it runs with them.
    assert meta['recipe']['memory_path_m'] == 0.0


def test_a_table_run_with_looks_looks_both_ways_before_its_first_stride(launch, probe,
                                                                         tmp_path):
    table = tmp_path / 'walk.yaml'
    save_q_table(table, np.tile([1.0, 0.0, 0.0], (27, 1)), fusion='fql', episodes=1, steps=1)
    launch('fql_policy', 'learner', *ROBOT, '--params-file', table, '-p', 'learning:=false',
           '-p', 'look:=true', '-p', 'look_every:=50')
    cmds = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    pubs = [probe.node.create_publisher(Range, t, SONAR_QOS) for t in SONAR_TOPICS]
    wait_for(lambda: all(p.get_subscription_count() for p in pubs), what='the learner')

    def send():
        msgs = scan_ranges(probe.node.get_clock().now().to_msg(), [2.0, 2.5, 2.0], 0.02, 4.0)
        for pub, msg in zip(pubs, msgs, strict=True):
            pub.publish(msg)

    def way():  # a turn's sign (+1 left, REP 103), or 0 for a stride
        answered(cmds, send, every=5.0)
        return 0 if cmds[-1].linear.x > 0 else int(math.copysign(1, cmds[-1].angular.z))
    assert [way() for _ in range(6)] == [-1, 1, 1, -1, 0, 0]


def test_a_setting_of_a_layer_that_is_off_is_named_as_ignored(launch):
    table = ('--params-file', PARAMS / 'q_table_shapes.yaml', '-p', 'learning:=false')
    learner = launch('fql_policy', 'learner', *ROBOT, *table, '-p', 'look:=false',
                     '-p', 'look_every:=6', '-p', 'roam_wander_p:=0.1')
    learner.wait_output('look_every 6 read only with look:=true, running a table: ignored')
    assert 'roam_wander_p 0.1 read only with roam:=true, running a table; ' in \
        learner.output()


def test_with_the_new_cell_reward_the_learner_waits_for_each_scans_pose(launch, probe):
    # The new-cell reward reads odometry as the memory does. (That the very first scan
    # waits too is not told apart here: the first best-effort scan is often lost.)
    from nav_msgs.msg import Odometry

    from fql_sonar.ros.odometry import ODOM_QOS, odometry_message

    # A long odom_timeout: the first decision may compile for a second, and must not be
    # taken for an answer that did not wait.
    learner = launch('fql_policy', 'learner', *ROBOT, '-p', 'new_cell_reward:=5.0',
                     '-p', 'odom_timeout:=5.0')
    cmds = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    pubs = [probe.node.create_publisher(Range, t, SONAR_QOS) for t in SONAR_TOPICS]
    odom = probe.node.create_publisher(Odometry, 'odom', ODOM_QOS)
    wait_for(lambda: all(p.get_subscription_count() for p in pubs)
             and odom.get_subscription_count(), what="the learner's sonar and odom readers")

    def scan_then_pose():
        """(answered before its pose came, answered at all)"""
        count = len(cmds)
        stamp = probe.node.get_clock().now().to_msg()
        for pub, msg in zip(pubs, scan_ranges(stamp, [2.0, 2.0, 2.0], 0.02, 2.5), strict=True):
            pub.publish(msg)
        time.sleep(1.5)  # nothing must happen: within odom_timeout it waits
        early = len(cmds) > count
        odom.publish(odometry_message(stamp, 1.0, 1.0, 0.0))
        deadline = time.monotonic() + 2.0
        while len(cmds) == count and time.monotonic() < deadline:
            time.sleep(0.01)
        return early, len(cmds) > count

    for _ in range(5):  # a best-effort scan can be lost: try again with a new one
        early, answered_it = scan_then_pose()
        assert not early, learner.output()
        if answered_it:
            break
    assert answered_it, learner.output()
    learner.wait_output('the new-cell reward is paid')


def test_sonar_mounts_that_are_not_three_pairs_are_refused_in_one_line(launch):
    learner = launch('fql_policy', 'learner', *ROBOT, '-p', 'sonar_memory:=true',
                     '-p', 'memory_mounts_m:=[0.1,0.0]')
    assert learner.wait(30) == 2
    (line,) = learner.output().strip().splitlines()
    assert line == ('learner: memory_mounts_m must hold 6 numbers (x, y of the left, front '
                    'and right sonars), got 2')
