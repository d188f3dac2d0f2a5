"""A tiny configuration of every experiment: outputs, columns, and one property."""

import csv
import dataclasses

import numpy as np
import pytest

from fql_policy import experiments
from fql_policy.agent import AgentConfig
from fql_policy.evaluate import run_episodes, summarise
from fql_policy.policies import Greedy
from fql_policy.robustness import CONDITIONS
from fql_policy.runs import learn
from fql_sim.config import WorldConfig
from fql_sonar.sonar_filter import FilterConfig


@pytest.fixture(scope='module')
def out(tmp_path_factory):
    d = tmp_path_factory.mktemp('experiments')
    experiments.main(['all', '--seeds', '2', '--episodes', '30', '--eval-episodes', '5',
                      '--eval-steps', '60', '--out', str(d), '--quiet'])
    return d


def rows(path):
    with path.open() as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize('name', ['fig5', 'fig7', 'fig8'])
def test_learning_curves_have_every_episode_and_label(out, name):
    assert (out / f'{name}.png').read_bytes()[:4] == b'\x89PNG'
    data = rows(out / f'{name}.csv')
    assert list(data[0]) == ['label', 'episode', 'reward_mean', 'reward_ci95', 'steps_mean',
                             'steps_ci95', 'collision_mean', 'collision_ci95',
                             'forward_mean', 'forward_ci95']
    labels = {r['label'] for r in data}
    assert len(labels) == {'fig5': 2, 'fig7': 2, 'fig8': 3}[name]
    assert len(data) == 30 * len(labels)


def test_trajectory_and_heatmap(out):
    assert (out / 'fig6.png').is_file() and (out / 'heatmap.png').is_file()
    path = rows(out / 'fig6.csv')
    assert list(path[0]) == ['step', 'row', 'col', 'heading', 'collided']
    table = rows(out / 'heatmap.csv')
    assert len(table) == 27 and table[0]['state'] == '000'
    assert {r['greedy'] for r in table} <= {'F', 'L', 'R'}


def test_baselines_table_and_a_trained_table_outlives_random(out):
    table = rows(out / 'baselines.csv')
    assert list(table[0])[:3] == ['policy', 'density', 'obstacle_fraction']
    assert {r['density'] for r in table} == {'sparse', 'medium', 'dense'}
    assert len(table) == 7 * 3
    for density in ('sparse', 'medium', 'dense'):
        def steps(policy, density=density):
            (r,) = [r for r in table if r['policy'] == policy and r['density'] == density]
            return float(r['mean_steps_before_collision'])

        assert steps('fql (default)') > 2 * steps('random (baseline)')
    fractions = [float(next(r for r in table if r['density'] == d)['obstacle_fraction'])
                 for d in ('sparse', 'medium', 'dense')]
    assert fractions == sorted(fractions)


def test_robustness_has_every_motion_condition_and_policy(out):
    table = rows(out / 'robustness.csv')
    assert {r['motion'] for r in table} == {'grid', 'continuous'}
    assert {r['condition'] for r in table} == set(CONDITIONS)
    policies = {r['policy'] for r in table}
    assert {'fql (robot recipe)', 'fuzzy (baseline)', 'random (baseline)'} <= policies
    assert len(table) == 2 * len(CONDITIONS) * len(policies)
    assert (out / 'robustness_continuous.png').read_bytes()[:4] == b'\x89PNG'
    random = [float(r['mean_steps_before_collision']) for r in table
              if r['policy'] == 'random (baseline)']
    assert max(random) < 60  # a random walk dies before the end of a 60-step episode


def test_a_table_trained_with_the_filter_survives_longer_with_it_under_loss():
    filt = FilterConfig(hold_scans=3)
    _, tables = learn(WorldConfig(dropout=0.3, steps_per_episode=100), AgentConfig('fql'),
                      [0, 1, 2], 150, lambda done, total: None, filt)
    unseen = WorldConfig(dropout=0.3, steps_per_episode=300)
    for q in tables:
        steps = [summarise(run_episodes(Greedy(q, 'fql'), unseen,
                                        list(range(10_000, 10_040)), np.random.default_rng(0),
                                        sonar_filter=f)[0])['mean_steps_before_collision']
                 for f in (filt, None)]
        assert steps[0] > 1.2 * steps[1], steps  # a lost echo read as open space kills


def test_robustness_refuses_a_missing_shipped_table_before_training(tmp_path, capsys):
    with pytest.raises(SystemExit, match='cannot read Q-table .*q_table.yaml'):
        experiments.main(['robustness', '--params', str(tmp_path), '--out', str(tmp_path),
                          '--quiet'])


def test_the_world_options_set_the_world_that_fig5_learns_in(tmp_path):
    from fql_policy.cli import batch_maker
    from fql_sonar.reward import PAPER_REWARD

    argv = ['fig5', '--seeds', '2', '--episodes', '4', '--quiet', '--world', 'shapes',
            '--map-family', 'rooms', '--hold-scans', '3']
    experiments.main([*argv, '--out', str(tmp_path / 'shapes')])
    experiments.main(['fig5', '--seeds', '2', '--episodes', '4', '--quiet',
                      '--out', str(tmp_path / 'paper')])
    shapes = (tmp_path / 'shapes' / 'fig5.csv').read_text()
    assert shapes != (tmp_path / 'paper' / 'fig5.csv').read_text()
    # The same numbers as learning in that world by hand, the filter in the loop.
    args = experiments.parse_args(argv)
    assert (args.base.map_family, args.base.cell_m, args.base.motion) == ('rooms', 0.15,
                                                                        'continuous')
    world = dataclasses.replace(args.base, reward=PAPER_REWARD)
    data, _ = learn(world, experiments.PAPER, [0, 1], 4, lambda *_: None,
                    FilterConfig(hold_scans=3), None, False, batch_maker(args))
    by_hand = tmp_path / 'by_hand.csv'
    experiments.write_curves(by_hand, {'with fuzzy reward': data})
    assert shapes.startswith(by_hand.read_text())


@pytest.mark.parametrize(('argv', 'message'), [
    (['fig6', '--world', 'shapes'], '--world: fig6 keeps a world of its own'),
    (['all', '--map-family', 'rooms'], '--map-family: fig6, baselines, robustness keep'),
    (['baselines', '--hold-scans', '3'], '--hold-scans: baselines keeps'),
    (['fig5', '--memory'], '--memory moves what it heard with odometry'),
    (['fig5', '--clusters', '3', '--map-family', 'rooms'], '--clusters is read only with'),
])
def test_a_world_option_an_experiment_would_ignore_is_refused(argv, message, capsys):
    with pytest.raises(SystemExit) as exit_:
        experiments.parse_args(argv)
    assert exit_.value.code == 2 and message in capsys.readouterr().err
