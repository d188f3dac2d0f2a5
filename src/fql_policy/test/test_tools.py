"""`train` and `evaluate` as a user runs them: the installed console scripts."""

import csv
import json
import signal
import subprocess
from pathlib import Path

import pytest
from ament_index_python.packages import get_package_prefix
from PIL import Image

from fql_policy.qtable import load_q_table

LIB = Path(get_package_prefix('fql_policy')) / 'lib' / 'fql_policy'


def run(tool, *args, check=True):
    return subprocess.run([str(LIB / tool), *map(str, args)], capture_output=True, text=True,
                          check=check, timeout=300)


@pytest.fixture(scope='module')
def trained(tmp_path_factory):
    d = tmp_path_factory.mktemp('train')
    out = run('train', '--episodes', 150, '--seed', 3,
              '--out', d / 'q.yaml', '--log', d / 'log.csv')
    return d, out


def test_train_writes_table_log_and_progress(trained):
    d, out = trained
    assert (d / 'q.yaml').is_file()
    rows = list(csv.DictReader((d / 'log.csv').open()))
    assert len(rows) == 150
    assert list(rows[0]) == ['episode', 'reward', 'steps', 'collision', 'alpha', 'epsilon']
    assert 'episode   150/150' in out.stdout and 'collision rate' in out.stdout


def evaluate(*args):
    return json.loads(run('evaluate', '--episodes', 60, '--json', *args).stdout)


def test_trained_table_beats_random_and_moves(trained):
    d, _ = trained
    learned = evaluate('--table', d / 'q.yaml')
    rand = evaluate('--baseline', 'random')
    assert learned['survival_rate'] > rand['survival_rate'] + 0.5
    assert learned['mean_steps_before_collision'] > 3 * rand['mean_steps_before_collision']
    assert learned['forward_fraction'] > 0.3
    assert learned['mean_cells_visited'] > 20


def test_plot_writes_a_png(trained, tmp_path):
    d, _ = trained
    run('evaluate', '--table', d / 'q.yaml', '--episodes', 2, '--plot', tmp_path / 't.png')
    assert (tmp_path / 't.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_evaluate_refuses_a_corrupt_table(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('learner:\n  ros__parameters:\n    q_table: [1.0]\n')
    out = run('evaluate', '--table', bad, check=False)
    assert out.returncode != 0
    assert 'missing q_table_shape' in out.stderr and 'Traceback' not in out.stderr


def test_train_refuses_bad_options(tmp_path):
    out = run('train', '--gamma', 2, '--out', tmp_path / 'q.yaml', check=False)
    assert out.returncode != 0 and 'gamma must be in' in out.stderr
    out = run('train', '--episodes', 0, check=False)
    assert out.returncode != 0 and 'must be >= 1' in out.stderr


@pytest.mark.parametrize('option', [('--new-cell-reward', 10), ('--hold-scans', 3)])
def test_train_refuses_what_paper_probes_cannot_see(tmp_path, option):
    out = run('train', '--fusion', 'paper_probe', *option, '--out', tmp_path / 'q.yaml',
              check=False)
    assert out.returncode != 0 and 'paper_probe probes a copy of the world' in out.stderr
    assert not (tmp_path / 'q.yaml').exists()


def ignore_sigint():
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # as a shell's `&` starts a job


@pytest.mark.parametrize('sig, start', [(signal.SIGINT, None), (signal.SIGTERM, None),
                                        (signal.SIGINT, ignore_sigint)],
                         ids=['ctrl-c', 'kill', 'ctrl-c-after-background-start'])
def test_ctrl_c_saves_what_was_learned(tmp_path, sig, start):
    out = tmp_path / 'q.yaml'
    proc = subprocess.Popen([str(LIB / 'train'), '--episodes', '100000', '--out', str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=start)
    assert proc.stdout.readline().startswith('episode')  # training is under way
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 0 and 'interrupted, saving' in err
    q, meta = load_q_table(out)
    assert meta['episodes'] > 0 and q.any()


def test_train_and_evaluate_in_the_robots_model(tmp_path):
    robot = ('--sonar-preset', 'hc_sr04', '--motion', 'continuous', '--hold-scans', 3)
    run('train', '--episodes', 20, '--steps-per-episode', 50, '--quiet', '--out',
        tmp_path / 'q.yaml', *robot)
    got = evaluate('--table', tmp_path / 'q.yaml', '--steps-per-episode', 100, *robot)
    assert (got['sonar'], got['motion'], got['hold_scans']) == ('hc_sr04', 'continuous', 3)
    assert 0 < got['mean_steps_before_collision'] <= 100


def test_committed_turns_change_what_a_controller_does():
    robot = ('--baseline', 'fuzzy', '--sonar-preset', 'hc_sr04', '--motion', 'continuous',
             '--steps-per-episode', 200)
    plain, firm = evaluate(*robot), evaluate(*robot, '--commit-turns')
    assert (plain['commit_turns'], firm['commit_turns']) == (False, True)
    assert firm['forward_fraction'] != plain['forward_fraction']


@pytest.mark.parametrize('args, message', [
    (('--sonar-preset', 'hc_sr04', '--dropout', 1.5), 'dropout must be in [0, 1]'),
    (('--motion', 'continuous', '--stride-m', 0.5), 'stride_m must be in (0, cell_m]'),
    (('--motion', 'continuous', '--plot', 'x.png'), '--plot draws grid motion only'),
    (('--hold-below', 0.5, '--contact-below', 0.6), 'contact_below_m must be <= hold_below_m'),
])
def test_evaluate_refuses_a_bad_model_option(tmp_path, args, message):
    out = run('evaluate', '--baseline', 'fuzzy', *args, check=False)
    assert out.returncode != 0
    assert message in out.stderr and 'Traceback' not in out.stderr


@pytest.mark.parametrize('motion', ['grid', 'continuous'])
def test_animate_writes_a_gif_of_the_first_episode(tmp_path, motion):
    gif = tmp_path / 'episode.gif'
    run('evaluate', '--baseline', 'fuzzy', '--episodes', 1, '--steps-per-episode', 12, '--motion',
        motion, '--animate', gif)
    with Image.open(gif) as im:
        assert im.format == 'GIF' and im.n_frames == 13  # the start and 12 steps
