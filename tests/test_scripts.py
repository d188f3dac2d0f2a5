"""The start scripts as a user runs them: failures named, usage on bad options, clean stops."""

import math
import os
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest
from helpers import ROOT, wait_for

pytestmark = pytest.mark.ros
WS = ROOT / 'ros2_ws'


def script(name, *args, timeout=120):
    return subprocess.run(['bash', str(WS / name), *map(str, args)], capture_output=True,
                          text=True, timeout=timeout, stdin=subprocess.DEVNULL)


@pytest.mark.parametrize('name', ['run_robot.sh', 'train_sim.sh', 'run_sim.sh',
                                  'run_emulated_robot.sh'])
def test_an_option_without_its_value_gets_a_usage_line(name):
    option = {'run_robot.sh': '--port', 'train_sim.sh': '--episodes', 'run_sim.sh': '--table',
              'run_emulated_robot.sh': '--seconds'}[name]
    out = script(name, option)
    assert out.returncode == 2
    assert out.stderr.startswith(f'{name}: {option} needs a value\n')
    assert f'bash ros2_ws/{name} [' in out.stderr and 'unbound variable' not in out.stderr


@pytest.mark.parametrize(('name', 'option', 'value'), [
    ('run_emulated_robot.sh', '--seconds', '-5'), ('run_emulated_robot.sh', '--seconds', 'abc'),
    ('train_sim.sh', '--episodes', '1.5'), ('run_sim.sh', '--episodes', 'ten'),
])
def test_a_number_that_is_not_one_is_refused_before_anything_starts(name, option, value):
    out = script(name, option, value)
    assert out.returncode == 2, out.stdout + out.stderr
    assert out.stderr.startswith(f"{name}: {option} must be a ") and f"got '{value}'" in out.stderr
    assert 'stopping after' not in out.stdout and 'training' not in out.stdout


def test_a_room_given_twice_is_refused_before_anything_starts(tmp_path):
    out = script('run_emulated_robot.sh', '--map', tmp_path / 'room.yaml', '--map-family',
                 'rooms')
    assert out.returncode == 2, out.stdout + out.stderr
    assert out.stderr.startswith('run_emulated_robot.sh: give --map or --map-family, not both')
    assert 'stopping after' not in out.stdout


def test_run_robot_exits_non_zero_naming_the_child_that_failed(tmp_path):
    bad = tmp_path / 'q.yaml'
    bad.write_text('learner:\n  ros__parameters:\n    q_table: [1, 2]\n')
    out = script('run_robot.sh', '--port', tmp_path / 'no-such-port', '--table', bad)
    assert out.returncode != 0
    assert 'run_robot.sh: learner exited (status 2) while the others ran' in out.stderr


def test_the_emulated_robot_stops_cleanly():
    out = script('run_emulated_robot.sh', '--seconds', 6)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert 'stopping after 6 s' in text and '[emulator] contacts ' in text
    # The default table is the CR-6 as built's, and its room the world it was trained in.
    assert 'in the shapes world for 6 s with ' + str(ROOT / 'params' / 'q_table_shapes.yaml') \
        in text, text
    for bad in ('Killed', 'Failed to publish', 'Traceback', 'closed by the other end',
                'ignored SIG', '[ERROR]'):
        assert bad not in text


def test_an_emulator_that_fails_to_start_is_named_at_once(tmp_path):
    # The script waits for the pty as long as the emulator lives (a first run compiles
    # for half a minute), and no longer.
    started = time.monotonic()
    out = script('run_emulated_robot.sh', '--map', tmp_path / 'none.yaml', '--seconds', 5)
    assert out.returncode == 1, out.stdout + out.stderr
    assert 'emulator: cannot read map' in out.stdout
    assert 'run_emulated_robot.sh: the emulator made no pty' in out.stderr
    assert time.monotonic() - started < 60 and '[learner]' not in out.stdout


def test_a_signal_to_the_script_alone_stops_it_without_waiting_out_its_time(tmp_path):
    # A supervisor signals the script's PID, not its process group (as a terminal's
    # Ctrl-C does): its run_for timer, an hour's sleep, must not hold it.
    log = tmp_path / 'run.log'
    with log.open('w') as f:
        run = subprocess.Popen(['bash', str(WS / 'run_emulated_robot.sh'), '--seconds', '3600'],
                               stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        wait_for(lambda: '[learner]' in log.read_text(), 60, 'the learner started')
        started = time.monotonic()
        run.send_signal(signal.SIGTERM)
        assert run.wait(60) != 0
    assert time.monotonic() - started < 30, log.read_text()
    assert '[emulator] contacts ' in log.read_text()


def test_an_emulated_robot_stopped_at_once_stops_at_once():
    # Stopped while its children are still starting: none may be left to a kill.
    out = script('run_emulated_robot.sh', '--seconds', 0)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert 'stopping after 0 s' in text and 'killing it' not in text, text


@pytest.mark.parametrize(('table', 'world'), [('q_table_shapes.yaml', 'shapes'),
                                               ('q_table.yaml', 'grid')])
def test_a_table_runs_in_the_sim_of_the_world_it_was_trained_in(table, world):
    args = ('--table', ROOT / 'params' / table) if table != 'q_table_shapes.yaml' else ()
    out = script('run_sim.sh', '--episodes', 1, *args, timeout=300)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert f'{table} for 1 episodes of 500 steps in the {world} sim' in text
    assert re.search(r'\[learner\] .*episodes 1  mean reward', text), text
    # Its recipe's world and filter: nothing differs from where it was trained.
    assert 'trained unlike where it runs' not in text, text


def descendants(pid):
    """Every process under pid, from /proc's children lists."""
    found, todo = [], [pid]
    while todo:
        try:
            with open(f'/proc/{todo[0]}/task/{todo[0]}/children') as f:
                kids = [int(k) for k in f.read().split()]
        except FileNotFoundError:
            kids = []
        found += kids
        todo = todo[1:] + kids
    return found


def command_line(pid):
    try:
        with open(f'/proc/{pid}/cmdline', 'rb') as f:
            return f.read().replace(b'\0', b' ').decode()
    except FileNotFoundError:
        return ''


def test_a_sim_that_dies_under_the_learner_ends_the_run_naming_it(tmp_path):
    # The learner waits for scans for ever: the script must not wait for it.
    log = tmp_path / 'run.log'
    with log.open('w') as f:
        run = subprocess.Popen(['bash', str(WS / 'run_sim.sh'), '--episodes', '1000'],
                               stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        try:
            wait_for(lambda: 'lockstep sim on a' in log.read_text(), 120, 'the sim started')
            [sim] = [p for p in descendants(run.pid) if 'lib/fql_sim/sim' in command_line(p)]
            os.kill(sim, signal.SIGKILL)
            assert run.wait(60) != 0
        finally:
            if run.poll() is None:
                run.send_signal(signal.SIGTERM)
                run.wait(30)
    text = log.read_text()
    assert 'run_sim.sh: sim exited (status 137) before learner was done' in text, text
    assert 'episodes 1000' not in text


def test_the_main_job_trains_the_cr6_as_built_on_request(tmp_path):
    from fql_policy.qtable import load_q_table

    out = tmp_path / 'q.yaml'
    run = script('train_sim.sh', '--world', 'shapes', '--episodes', 2, '--out', out, '--',
                 '--agents', 2, '--validate-episodes', 2, '--validate-steps', 50, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    q, meta = load_q_table(out)
    recipe = meta['recipe']
    assert (recipe['world'], recipe['sonar_box'], recipe['map_family']) == (
        'shapes', True, 'indoor')
    assert recipe['box_plane_deg'] == [18.0, 30.0]
    # train_sim.sh spells train_robot.yaml's learner settings out for train_batch.
    import yaml
    robot = yaml.safe_load((ROOT / 'params' / 'train_robot.yaml').read_text())
    learner = robot['/**/learner']['ros__parameters']
    assert {k: recipe[k] for k in learner if k != 'run'} == {
        k: v for k, v in learner.items() if k != 'run'}
    assert meta['run'] == {'sonar_memory': True, 'commit_turns': True, 'look': True}
    assert run.stdout.count('<- kept') == 1 and f'wrote {out}' in run.stdout
    # And a figure of it, outside the repository, for a look.
    figure = re.search(r'^wrote (/tmp/fql_main_job\.\w+/shape_world\.png)$', run.stdout,
                       re.M)
    assert figure and Path(figure[1]).read_bytes()[:4] == b'\x89PNG', run.stdout
    assert re.search(r'^corridors: survived \d+ of 20', run.stdout, re.M), run.stdout


def test_the_main_job_killed_stops_its_training_and_keeps_the_table(tmp_path):
    # A supervisor signals the script's PID alone: the training under it must stop too.
    out = tmp_path / 'q.yaml'
    out.write_text('the table of an earlier run\n')
    log = tmp_path / 'run.log'
    with log.open('w') as f:
        run = subprocess.Popen(['bash', str(WS / 'train_sim.sh'), '--episodes', '100000',
                                '--out', str(out)], stdout=f, stderr=subprocess.STDOUT,
                               stdin=subprocess.DEVNULL)
        wait_for(lambda: '  episode ' in log.read_text(), 120, 'the training under way')
        run.send_signal(signal.SIGTERM)
        assert run.wait(60) != 0
    text = log.read_text()
    assert 'before the tables were chosen: ' + f'{out} is as it was' in text, text
    assert out.read_text() == 'the table of an earlier run\n'


def test_the_emulated_robot_walks_on_the_physics_without_touching_anything():
    out = script('run_emulated_robot.sh', '--physics', 'mujoco', '--seconds', 60,
                 '--map-family', 'rooms', '--table', ROOT / 'params' / 'q_table_shapes.yaml',
                 timeout=300)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert '[emulator] contacts 0, moves blocked 0' in text
    assert 'with sonar_memory, commit_turns, look' in text
    start = re.search(r'standing at \(([-\d.]+), ([-\d.]+)\) m', text)
    end = re.search(r'falls 0, true pose \(([-\d.]+), ([-\d.]+)\) m', text)
    assert start and end, text
    walked = math.dist(map(float, start.groups()), map(float, end.groups()))
    assert walked > 0.3, text  # the physics' body, not the gait's sums, got somewhere
