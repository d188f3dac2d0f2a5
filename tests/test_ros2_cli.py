"""The ros2 subset in ros2_ws/bin, run as a user runs it, against real nodes."""

import re
import signal
import subprocess
from pathlib import Path

import pytest
from geometry_msgs.msg import Twist
from helpers import PARAMS, ROOT, Probe, wait_for

from fql_policy.qtable import load_q_table
from fql_sonar.ros.messages import CMD_VEL_QOS

pytestmark = pytest.mark.ros
ROS2 = str(ROOT / 'ros2_ws' / 'bin' / 'ros2')


def ros2(*args, timeout=30, cwd=None):
    return subprocess.run([ROS2, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd)


@pytest.fixture
def sim_20hz(tmp_path):
    p = subprocess.Popen([ROS2, 'run', 'fql_sim', 'sim', '--ros-args', '-p', 'mode:=realtime',
                          '-p', 'rate_hz:=20.0', '-p', 'seed:=5'],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp_path,
                         start_new_session=True)
    # The commands wait 3 s for discovery, as ros2cli does; a sim slow to start (numba,
    # a loaded machine) must not make them miss it.
    probe = Probe()
    try:
        wait_for(lambda: probe.node.count_publishers('/sonar/front') >= 1, 60, 'the sim')
    finally:
        probe.close()
    yield p
    p.send_signal(signal.SIGINT)
    p.wait(10)


def test_help_says_it_is_a_subset():
    out = ros2('--help')
    assert out.returncode == 0 and 'subset of ros2cli' in out.stdout
    assert 'subset of ros2cli' in ros2('topic', '--help').stdout


def test_echo_once_prints_one_range_in_ros2cli_layout(sim_20hz):
    out = ros2('topic', 'echo', '/sonar/front', '--once', timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.count('---') == 1
    assert re.search(r'^header:\n  stamp:\n    sec: \d+\n    nanosec: \d+\n'
                     r'  frame_id: sonar_front_link\nradiation_type: 0\n', out.stdout, re.M)
    assert 'max_range: 2.5\n' in out.stdout


def test_echo_streams_until_stopped(sim_20hz, tmp_path):
    log = tmp_path / 'echo.txt'
    with log.open('w') as f:
        p = subprocess.Popen([ROS2, 'topic', 'echo', 'sonar/left', 'sensor_msgs/msg/Range',
                              '--csv'], stdout=f, stderr=subprocess.STDOUT)
        wait_for(lambda: log.read_text().count('\n') >= 5, what='five csv lines')
        p.send_signal(signal.SIGINT)
        assert p.wait(10) == 0
    first = log.read_text().splitlines()[0].split(',')
    assert first[2] == 'sonar_left_link' and len(first) == 9


def test_echo_started_before_the_sim_hears_its_best_effort_sonar(tmp_path, probe):
    log = tmp_path / 'echo.txt'
    with log.open('w') as f:
        echo = subprocess.Popen([ROS2, 'topic', 'echo', 'sonar/left', 'sensor_msgs/msg/Range',
                                 '--csv'], stdout=f, stderr=subprocess.STDOUT)
        try:
            # Its reader exists before any publisher does: no QoS to copy.
            wait_for(lambda: probe.node.count_subscribers('/sonar/left') >= 1, what='echo')
            sim = subprocess.Popen([ROS2, 'run', 'fql_sim', 'sim', '--ros-args', '-p',
                                    'mode:=realtime', '-p', 'rate_hz:=20.0'],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                   cwd=tmp_path, start_new_session=True)
            try:
                wait_for(lambda: log.read_text().count('\n') >= 3, 30, 'three csv lines')
            finally:
                sim.send_signal(signal.SIGINT)
                sim.wait(10)
        finally:
            echo.send_signal(signal.SIGINT)
            echo.wait(10)


def test_hz_reports_the_published_rate(sim_20hz, tmp_path):
    log = tmp_path / 'hz.txt'
    with log.open('w') as f:
        p = subprocess.Popen([ROS2, 'topic', 'hz', '/sonar/front'], stdout=f)
        wait_for(lambda: log.read_text().count('average rate') >= 3, what='three hz reports')
        p.send_signal(signal.SIGINT)
        p.wait(10)
    rates = [float(r) for r in re.findall(r'average rate: ([\d.]+)', log.read_text())]
    assert 15.0 < rates[-1] < 25.0
    assert re.search(r'\tmin: [\d.]+s max: [\d.]+s std dev: [\d.]+s window: \d+',
                     log.read_text())


def test_hz_waits_for_a_topic_that_is_not_there_yet(probe, tmp_path):
    out, err = tmp_path / 'hz.txt', tmp_path / 'hz.err'
    with out.open('w') as f, err.open('w') as e:
        p = subprocess.Popen([ROS2, 'topic', 'hz', '/late_cmd'], stdout=f, stderr=e)
        try:
            wait_for(lambda: 'does not appear to be published yet' in err.read_text(),
                     what='the warning that the topic is not there')
            pub = probe.node.create_publisher(Twist, 'late_cmd', CMD_VEL_QOS)
            timer = probe.node.create_timer(0.05, lambda: pub.publish(Twist()))
            wait_for(lambda: 'average rate' in out.read_text(), 60, 'a rate once it appears')
            timer.cancel()
        finally:
            p.send_signal(signal.SIGINT)
            p.wait(10)


def test_list_shows_topics_with_types(sim_20hz):
    # The sim may still be starting (a fresh install compiles its ray caster once).
    out = wait_for(lambda: (r := ros2('topic', 'list', '-t')).returncode == 0
                   and '/sonar/front' in r.stdout and r, what='the sim in topic list')
    assert '/sonar/front [sensor_msgs/msg/Range]' in out.stdout
    assert '/cmd_vel [geometry_msgs/msg/Twist]' in out.stdout


def test_pub_drives_a_subscriber(probe):
    got = probe.collect(Twist, 'cmd_vel', CMD_VEL_QOS)
    out = ros2('topic', 'pub', '--once', '/cmd_vel', 'geometry_msgs/msg/Twist',
               '{linear: {x: 0.1}, angular: {z: -0.5}}')
    assert out.returncode == 0, out.stderr
    (msg,) = wait_for(lambda: got, what='the published Twist')
    assert (msg.linear.x, msg.angular.z) == (0.1, -0.5)


def test_pub_names_a_bad_field():
    out = ros2('topic', 'pub', '--once', '/cmd_vel', 'geometry_msgs/msg/Twist',
               '{linear: {w: 1}}')
    assert out.returncode == 1 and "no field 'linear.w'" in out.stderr


def test_run_passes_parameters_and_param_dump_shows_them(sim_20hz):
    out = ros2('param', 'dump', '/sim')
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith('/sim:\n  ros__parameters:\n')
    assert '    seed: 5\n' in out.stdout and '    mode: realtime\n' in out.stdout


def test_pkg_prefix_finds_the_installed_params_as_ros2pkg_does():
    share = Path(ros2('pkg', 'prefix', '--share', 'fql_policy').stdout.strip())
    assert (share / 'params' / 'q_table.yaml').read_text() == \
        (ROOT / 'params' / 'q_table.yaml').read_text()
    assert share.parent.parent == Path(ros2('pkg', 'prefix', 'fql_policy').stdout.strip())
    out = ros2('pkg', 'prefix', 'no_such_package')
    assert (out.returncode, out.stderr.strip()) == (1, 'Package not found')


def test_run_errors_match_ros2run():
    out = ros2('run', 'no_such_package', 'x')
    assert (out.returncode, out.stderr.strip()) == (1, "Package 'no_such_package' not found")
    out = ros2('run', 'fql_policy', 'lerner')
    assert out.returncode == 1 and out.stderr.startswith('No executable found')
    assert '- learner' in out.stderr and '- train' in out.stderr


def test_param_dump_of_a_learner_loads_back(launch, tmp_path):
    launch('fql_sim', 'sim', '--params-file', PARAMS / 'sim.yaml')
    learner = launch('fql_policy', 'learner', '--params-file', PARAMS / 'learner.yaml',
                     '-p', f'save_path:={tmp_path / "q.yaml"}')
    learner.wait_output('episodes 10')
    out = ros2('param', 'dump', '/learner')
    assert out.returncode == 0, out.stderr
    dump = tmp_path / 'dump.yaml'
    dump.write_text(out.stdout)
    q, meta = load_q_table(dump)
    assert meta['episodes'] >= 10 and q.any()
    again = launch('fql_policy', 'learner', '--params-file', dump, '-p', 'learning:=false',
                   '-p', 'max_episodes:=1', '-r', '__node:=learner', log='again')
    assert again.wait(60) == 0, again.output()
    assert f'from the table in {dump}' in again.output()


def node_pid(wrapper):
    """The node that `ros2 run` started, from the wrapper's children."""
    def child():
        path = f'/proc/{wrapper.pid}/task/{wrapper.pid}/children'
        with open(path) as f:
            pids = f.read().split()
        return int(pids[0]) if pids else None

    return wait_for(child, what='the node under ros2 run')


def alive(pid):
    try:
        with open(f'/proc/{pid}/stat') as f:
            return f.read().split()[2] != 'Z'
    except FileNotFoundError:
        return False


@pytest.mark.parametrize('sig', [signal.SIGKILL, signal.SIGHUP])
def test_ros2_run_takes_its_node_down_with_it(tmp_path, sig):
    out = tmp_path / 'q.yaml'
    wrapper = subprocess.Popen([ROS2, 'run', 'fql_policy', 'learner', '--ros-args',
                                '-p', f'save_path:={out}', '-p', 'autosave_steps:=0'],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               cwd=tmp_path, start_new_session=True)
    pid = node_pid(wrapper)
    for line in wrapper.stdout:
        if 'learning with fusion' in line:
            break
    wrapper.send_signal(sig)  # a closed terminal, or kill -9 of the wrapper
    wrapper.wait(10)
    wait_for(lambda: not alive(pid), what='the node to exit')
    load_q_table(out)  # it got SIGTERM, so it saved on the way out


@pytest.fixture
def two_busy_processes():
    busy = [subprocess.Popen(['python3', '-c', 'while True: pass']) for _ in range(2)]
    yield
    for p in busy:
        p.kill()
        p.wait()


def test_list_and_echo_see_the_sim_on_a_loaded_machine(sim_20hz, two_busy_processes):
    # Each call on its own, no retry: a fresh command must see the graph at once.
    lists = [ros2('topic', 'list') for _ in range(10)]
    assert sum('/sonar/front' in r.stdout for r in lists) == 10, [r.stdout for r in lists]
    echoes = [ros2('topic', 'echo', '/sonar/front', '--once') for _ in range(10)]
    assert sum('radiation_type' in r.stdout for r in echoes) == 10, [r.stderr for r in echoes]


def test_a_command_whose_spin_fails_after_ctrl_c_shut_rclpy_down_stops_cleanly():
    # Ctrl-C mid-spin: rclpy's handler shuts the context down while a spin is past
    # rclpy.ok(), which then fails. `topic echo` exited 1 with "failed to create timer:
    # the given context is not valid" once in three runs of the suite.
    import sys

    import rclpy
    sys.path.insert(0, str(ROOT / 'ros2_ws' / 'bin'))
    from ros2lite.graph import command_node

    with command_node('_test_stopped') as node:
        rclpy.shutdown()
        rclpy.spin_once(node, timeout_sec=0.01)  # fails: the context is gone
    with pytest.raises(RuntimeError, match='an error of its own'), \
            command_node('_test_failing'):
        raise RuntimeError('an error of its own')
