import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import yaml

from fql_policy.agent import Fusion
from fql_policy.qtable import QTableError, load_q_table, save_q_table


def table(seed=0):
    return np.random.default_rng(seed).normal(size=(27, 3))


def test_round_trip_is_exact(tmp_path):
    q = table()
    path = tmp_path / 'q.yaml'
    save_q_table(path, q, fusion='paper', episodes=412, steps=183000)
    q2, meta = load_q_table(path)
    assert np.array_equal(q, q2)
    assert meta == {'fusion': 'paper', 'episodes': 412, 'steps': 183000}
    params = yaml.safe_load(path.read_text())['learner']['ros__parameters']
    assert params['q_table_shape'] == [27, 3]
    assert params['actions'] == ['forward', 'turn_left', 'turn_right']
    assert all(isinstance(v, float) for v in params['q_table'])


def test_integral_values_are_still_written_as_floats(tmp_path):
    path = tmp_path / 'q.yaml'
    save_q_table(path, np.zeros((27, 3)))
    assert 'q_table: [0.0, 0.0' in path.read_text()


def test_loads_through_a_real_rclpy_node(tmp_path):
    rclpy = pytest.importorskip('rclpy')
    from rclpy.context import Context
    from rclpy.node import Node

    q = table(1)
    path = tmp_path / 'q.yaml'
    save_q_table(path, q, fusion='fql', episodes=3)
    ctx = Context()
    rclpy.init(args=['--ros-args', '--params-file', str(path)], context=ctx)
    try:
        node = Node('learner', context=ctx, automatically_declare_parameters_from_overrides=True)
        assert list(node.get_parameter('q_table').value) == q.ravel().tolist()
        assert node.get_parameter('fusion').value == 'fql'
        assert node.get_parameter('episodes').value == 3
        node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)


def rewrite(path, **changes):
    doc = yaml.safe_load(path.read_text())
    doc['learner']['ros__parameters'].update(changes)
    path.write_text(yaml.safe_dump(doc))


@pytest.mark.parametrize(
    ('changes', 'message'),
    [
        ({'q_table_shape': [27, 4]}, 'q_table_shape is'),
        ({'actions': ['forward', 'left', 'right']}, 'actions is'),
        ({'membership_spread': 1000.0}, 'membership_spread is'),
        ({'membership_centres_cm': [0.0, 100.0, 200.0]}, 'membership_centres_cm is'),
        ({'q_table': [0.0] * 80}, 'has 80 values'),
        ({'q_table': [0] * 81}, 'list of floats'),
        ({'q_table': 'zeros'}, 'list of floats'),
        ({'q_table': [float('nan')] * 81}, 'NaN or inf'),
    ],
)
def test_mismatch_is_refused_naming_the_field(tmp_path, changes, message):
    path = tmp_path / 'q.yaml'
    save_q_table(path, table())
    rewrite(path, **changes)
    with pytest.raises(QTableError, match=message):
        load_q_table(path)


@pytest.mark.parametrize(
    ('text', 'message'),
    [
        ('learner: [unclosed', 'cannot read'),
        ('', 'one node name'),
        ('a: 1\nb: 2\n', 'one node name'),
        ('learner: {x: 1}\n', 'no ros__parameters'),
        ('learner:\n  ros__parameters: {q_table: []}\n', 'missing q_table_shape'),
        ('!!python/object/apply:os.system ["true"]\n', 'cannot read'),
    ],
)
def test_corrupt_files_are_refused(tmp_path, text, message):
    path = tmp_path / 'q.yaml'
    path.write_text(text)
    with pytest.raises(QTableError, match=message):
        load_q_table(path)


def test_missing_file_is_refused(tmp_path):
    with pytest.raises(QTableError, match='cannot read'):
        load_q_table(tmp_path / 'nope.yaml')


def test_save_refuses_bad_tables(tmp_path):
    with pytest.raises(QTableError, match='27x3'):
        save_q_table(tmp_path / 'q.yaml', np.zeros(81))
    with pytest.raises(QTableError, match='NaN or inf'):
        save_q_table(tmp_path / 'q.yaml', np.full((27, 3), np.inf))
    with pytest.raises(QTableError, match='must be a bool'):
        save_q_table(tmp_path / 'q.yaml', np.zeros((27, 3)), seeds={'a': 1})
    with pytest.raises(QTableError, match='seeds mixes types'):
        save_q_table(tmp_path / 'q.yaml', np.zeros((27, 3)), seeds=[1, 'two'])
    assert not (tmp_path / 'q.yaml').exists()


SAVER = textwrap.dedent('''
    import sys
    import numpy as np
    from fql_policy.qtable import save_q_table
    path = sys.argv[1]
    k = 0
    while True:
        k += 1
        save_q_table(path, np.full((27, 3), float(k)), episodes=k)
        print(k, flush=True)
''')


def test_a_kill_during_saves_leaves_a_whole_table(tmp_path):
    path = tmp_path / 'q.yaml'
    for round_ in range(5):
        proc = subprocess.Popen([sys.executable, '-c', SAVER, str(path)], stdout=subprocess.PIPE)
        for _ in range(1 + 7 * round_):  # kill at a different point each round
            assert proc.stdout.readline().strip().isdigit()
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        proc.stdout.close()
        q, meta = load_q_table(path)
        assert np.all(q == float(meta['episodes']))
    leftovers = [p.name for p in tmp_path.iterdir() if p.name != 'q.yaml']
    assert all(name.endswith('.tmp') for name in leftovers)


def test_a_save_removes_temp_files_left_by_a_killed_save(tmp_path):
    path = tmp_path / 'q.yaml'
    stale = [tmp_path / '.q.yaml.abc123.tmp', tmp_path / '.q.yaml.xyz.tmp']
    for s in stale:
        s.write_text('')
    other = tmp_path / '.other.yaml.abc.tmp'  # another table's: not ours to remove
    other.write_text('')
    save_q_table(path, table())
    assert not any(s.exists() for s in stale) and other.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ['.other.yaml.abc.tmp', 'q.yaml']


@pytest.mark.parametrize(('umask', 'mode'), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_a_saved_table_follows_the_umask(tmp_path, umask, mode):
    import os

    old = os.umask(umask)
    try:
        save_q_table(tmp_path / 'q.yaml', table())
    finally:
        os.umask(old)
    assert (tmp_path / 'q.yaml').stat().st_mode & 0o777 == mode


def test_keep_backup_copies_an_existing_table(tmp_path):
    from fql_policy.qtable import keep_backup

    path = tmp_path / 'q.yaml'
    assert keep_backup(path) is None
    save_q_table(path, table(1), episodes=9, steps=90)
    assert keep_backup(path) == tmp_path / 'q.yaml.bak'
    assert load_q_table(tmp_path / 'q.yaml.bak')[1]['episodes'] == 9 and path.exists()


@pytest.mark.parametrize(('key', 'fqn', 'matches'), [
    ('learner', '/learner', True),
    ('/learner', '/learner', True),
    ('learner', '/r1/learner', False),
    ('/**', '/r1/learner', True),
    ('/**/learner', '/learner', True),
    ('/**/learner', '/a/b/learner', True),
    ('/*/learner', '/r1/learner', True),
    ('/*/learner', '/learner', False),
    ('/r1/learner', '/r2/learner', False),
    ('driver', '/learner', False),
])
def test_node_matches_like_rcl(key, fqn, matches):
    from fql_policy.qtable import node_matches

    assert node_matches(key, fqn) is matches


def test_params_files_reads_only_ros_args_sections():
    from pathlib import Path

    from fql_sonar.ros_args import params_files

    argv = ['learner', '--params-file', 'not-ros.yaml', '--ros-args', '--params-file', 'a.yaml',
            '-p', 'x:=1', '--', '--params-file', 'b.yaml', '--ros-args', '--params-file', 'c.yaml']
    assert params_files(argv) == [Path('a.yaml'), Path('c.yaml')]


def test_table_sources_tell_ours_from_another_nodes(tmp_path):
    from fql_policy.qtable import table_sources

    ours, theirs, plain = tmp_path / 'ours.yaml', tmp_path / 'theirs.yaml', tmp_path / 'p.yaml'
    save_q_table(ours, table())
    save_q_table(theirs, table(), node='driver')
    plain.write_text('learner:\n  ros__parameters:\n    seed: 1\n')
    source, others, section = table_sources([plain, ours], '/learner')
    assert (source, others, len(section['q_table'])) == (ours, [], 81)
    assert table_sources([theirs], '/learner') == (None, [(theirs, 'driver')], {})
    assert table_sources([ours], '/r1/learner') == (None, [(ours, 'learner')], {})


def test_an_enum_member_is_written_as_its_plain_value(tmp_path):
    save_q_table(tmp_path / 'q.yaml', np.zeros((27, 3)), fusion=Fusion.CRISP)
    assert '    fusion: crisp\n' in (tmp_path / 'q.yaml').read_text()
    assert load_q_table(tmp_path / 'q.yaml')[1]['fusion'] == 'crisp'


def test_a_stale_temp_goes_but_a_live_writers_stays(tmp_path):
    import os
    import subprocess
    import sys

    from fql_policy.qtable import save_q_table

    path = tmp_path / 'q.yaml'
    other = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(30)'])
    try:
        live = tmp_path / f'.q.yaml.{other.pid}.abc.tmp'  # another learner, mid-save
        dead = tmp_path / '.q.yaml.999999999.abc.tmp'  # a save killed long ago
        old = tmp_path / '.q.yaml.abc.tmp'  # a save from before temps named their writer
        for f in (live, dead, old):
            f.write_text('partial')
        save_q_table(path, np.zeros((27, 3)))
        assert live.exists() and not dead.exists() and not old.exists()
        assert not list(tmp_path.glob(f'.q.yaml.{os.getpid()}.*.tmp'))  # ours was renamed
    finally:
        other.kill()
        other.wait()


def test_a_save_path_is_held_by_one_process(tmp_path):
    import subprocess
    import sys

    from fql_policy.qtable import QTableError, hold_save_path

    path = tmp_path / 'q.yaml'
    script = (f'from fql_policy.qtable import hold_save_path; import time; '
              f'h = hold_save_path({str(path)!r}); print("held", flush=True); time.sleep(30)')
    holder = subprocess.Popen([sys.executable, '-c', script], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline() == 'held\n'
        with pytest.raises(QTableError, match=f'save_path of process {holder.pid}, which is'):
            hold_save_path(path)
    finally:
        holder.kill()
        holder.wait()
    hold_save_path(path).close()  # the lock went with its process


def test_a_recipe_round_trips_and_the_file_checks_itself(tmp_path):
    path = tmp_path / 'q.yaml'
    q = np.arange(81.0).reshape(27, 3) / 7
    recipe = {'sonar_preset': 'hc_sr04', 'sonar_hold_scans': 3, 'commit_turns': False,
              'sonar_angles_deg': (45.0, 0.0, -45.0), 'map_path': None, 'gamma': 0.95}
    save_q_table(path, q, recipe=recipe, fusion='fql', episodes=200, steps=35819)
    loaded, meta = load_q_table(path)
    assert np.array_equal(loaded, q)
    assert meta == {'fusion': 'fql', 'episodes': 200, 'steps': 35819,
                    'recipe': {'sonar_preset': 'hc_sr04', 'sonar_hold_scans': 3,
                               'commit_turns': False, 'sonar_angles_deg': [45.0, 0.0, -45.0],
                               'gamma': 0.95}}
    text = path.read_text()
    assert text.startswith('learner:\n  ros__parameters:\n    table_format: 2\n')
    assert text.splitlines()[-1].startswith('    digest: ')


def test_a_table_file_cut_anywhere_or_edited_is_refused(tmp_path):
    path = tmp_path / 'q.yaml'
    save_q_table(path, np.ones((27, 3)), recipe={'seed': 7}, fusion='fql', episodes=200,
                 steps=35819)
    text = path.read_text()
    cuts = [text.index('steps: 35819') + len('steps: 358'), text.index('recipe:'),
            text.index('seed: 7') + len('seed: '), len(text) - 5]
    for cut in cuts:
        path.write_text(text[:cut])
        with pytest.raises(QTableError):
            load_q_table(path)
    path.write_text(text.replace('seed: 7', 'seed: 8'))
    with pytest.raises(QTableError, match='the digest does not match'):
        load_q_table(path)


def test_a_table_without_a_format_still_loads(tmp_path):
    path = tmp_path / 'old.yaml'
    save_q_table(path, np.ones((27, 3)), fusion='fql', episodes=3, steps=30)
    lines = [line for line in path.read_text().splitlines()
             if not line.strip().startswith(('table_format', 'digest'))]
    path.write_text('\n'.join(lines) + '\n')
    q, meta = load_q_table(path)
    assert q.shape == (27, 3) and 'recipe' not in meta and meta['steps'] == 30


def test_a_run_map_round_trips_and_a_bad_one_is_refused(tmp_path):
    path = tmp_path / 'q.yaml'
    run = {'sonar_memory': True, 'commit_turns': False}
    save_q_table(path, np.ones((27, 3)), recipe={'seed': 7}, run=run, fusion='fql',
                 episodes=2, steps=20)
    assert load_q_table(path)[1]['run'] == run
    for bad, message in (({'wander': True}, 'run: unknown setting wander'),
                         ({'sonar_memory': 1}, 'run: sonar_memory must be true or false')):
        with pytest.raises(ValueError, match=message):
            save_q_table(path, np.ones((27, 3)), run=bad, fusion='fql', episodes=2, steps=20)
        text = path.read_text().replace('run: {sonar_memory: true, commit_turns: false}',
                                        f'run: {yaml.safe_dump(bad, default_flow_style=True)}')
        edited = tmp_path / 'edited.yaml'
        edited.write_text('\n'.join(line for line in text.splitlines()
                                    if 'digest' not in line and 'table_format' not in line))
        with pytest.raises(QTableError, match=message):
            load_q_table(edited)
