import signal
import subprocess
import sys

import pytest

from fql_policy.qtable import load_q_table
from fql_policy.train_batch import choose, main

SMALL = ['--world', 'shapes', '--sonar-preset', 'hc_sr04', '--motion', 'continuous',
         '--map-family', 'rooms', '--episodes', '3', '--steps-per-episode', '20',
         '--validate-episodes', '3', '--validate-steps', '30']


def test_the_most_surviving_table_that_walks_enough_is_kept():
    scores = [(0.9, 0.2), (0.7, 0.6), (0.8, 0.5), (0.8, 0.45)]
    assert choose(scores, 0.4) == 2  # 0.9 walks too little; 0.8 / 0.5 beats 0.8 / 0.45
    assert choose(scores, 0.7) == 0  # none walks enough: the most surviving of all


def test_it_trains_several_agents_and_writes_the_kept_one_with_its_seed(tmp_path, capsys):
    out = tmp_path / 'q.yaml'
    main([*SMALL, '--agents', '3', '--seed', '5', '--sonar-box', '--out', str(out)])
    printed = capsys.readouterr().out
    q, meta = load_q_table(out)
    kept = [line for line in printed.splitlines() if line.endswith('<- kept')]
    assert len(kept) == 1 and f'(seed {meta["recipe"]["seed"]})' in kept[0]
    assert meta['recipe']['seed'] in (5, 6, 7)
    assert meta['recipe']['world'] == 'shapes' and meta['recipe']['sonar_box'] is True
    assert meta['run'] == {'sonar_memory': True, 'commit_turns': True, 'look': True}
    assert sum(line.startswith('agent ') for line in printed.splitlines()) == 3


def test_on_the_indoor_mix_a_table_is_judged_by_its_worst_family(tmp_path, capsys):
    main([*SMALL, '--map-family', 'indoor', '--validate-episodes', '5', '--agents', '2',
          '--out', str(tmp_path / 'q.yaml')])
    lines = capsys.readouterr().out.splitlines()
    validated = [line for line in lines if line.startswith('  validated')]
    agents = [line for line in lines if line.startswith('agent ')]
    assert len(validated) == len(agents) == 2
    for each, agent in zip(validated, agents, strict=True):
        families = dict(part.rsplit(' ', 1) for part in each.split('survival ')[1].split(', '))
        assert sorted(families) == ['corridors', 'furniture', 'pillars', 'rooms', 'slanted']
        worst = min(float(v) for v in families.values())
        assert f'survival {worst:.2f},' in agent


@pytest.mark.parametrize('extra, says', [
    (['--fusion', 'paper_probe'], 'the batched agent runs'),
    (['--world', 'grid', '--motion', 'grid'], 'it needs --motion continuous'),
])
def test_what_it_cannot_do_is_refused_with_the_reason(tmp_path, capsys, extra, says):
    with pytest.raises(SystemExit) as stop:
        main([*SMALL, *extra, '--out', str(tmp_path / 'q.yaml')])
    assert says in str(stop.value)
    assert not (tmp_path / 'q.yaml').exists()


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_a_run_stopped_early_says_so_and_leaves_the_table_it_had(tmp_path, sig):
    out = tmp_path / 'q.yaml'
    out.write_text('the table of an earlier run\n')
    run = subprocess.Popen([sys.executable, '-m', 'fql_policy.train_batch', *SMALL,
                            '--episodes', '100000', '--out', str(out)],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert run.stdout.readline().startswith('train_batch: 8 agents, 100000 episodes')
    assert run.stdout.readline().startswith('  episode ')  # learning, past the set-up
    run.send_signal(sig)
    _, err = run.communicate(timeout=60)
    assert run.returncode == 1, err
    assert err.startswith('train_batch: stopped after ') and err.endswith(
        f'before the tables were chosen: {out} is as it was\n'), err
    assert out.read_text() == 'the table of an earlier run\n'
