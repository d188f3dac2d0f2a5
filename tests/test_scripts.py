"""The start scripts as a user runs them: failures named, usage on bad options, clean stops."""

import subprocess

import pytest
from helpers import ROOT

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
    for bad in ('Killed', 'Failed to publish', 'Traceback', 'closed by the other end',
                'ignored SIG', '[ERROR]'):
        assert bad not in text


def test_an_emulated_robot_stopped_at_once_stops_at_once():
    # Stopped while its children are still starting: none may be left to a kill.
    out = script('run_emulated_robot.sh', '--seconds', 0)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert 'stopping after 0 s' in text and 'killing it' not in text, text
