import pytest

from fql_policy.indoor_report import recipe, seeds_meeting_targets
from fql_policy.qtable import save_q_table


def row(family, mode, seed, survival, forward, policy='main job'):
    return {'family': family, 'policy': policy, 'mode': mode, 'seed': seed,
            'survival_rate': survival, 'forward_fraction': forward}


def test_a_seed_meets_the_targets_only_on_every_random_family():
    seeds = [row('random, 8 blobs', 'robot', 0, 0.96, 0.6),
             row('random, 14 blobs', 'robot', 0, 0.95, 0.5),  # on the bounds: met
             row('random, 8 blobs', 'robot', 1, 1.0, 0.7),
             row('random, 14 blobs', 'robot', 1, 0.94, 0.7),  # survives too seldom
             row('corridors', 'robot', 0, 0.5, 0.1),  # not a random family
             row('random, 8 blobs', 'alone', 0, 0.9, 0.39),
             row('random, 8 blobs', 'alone', 1, 0.9, 0.4),
             row('random, 8 blobs', 'robot', 0, 0.5, 0.1, policy='paper fusion')]
    assert seeds_meeting_targets(seeds) == {('main job', 'robot'): (1, 2),
                                            ('main job', 'alone'): (1, 2),
                                            ('paper fusion', 'robot'): (0, 1)}


RECIPE = {'sonar_preset': 'hc_sr04', 'cone_deg': 30.0, 'motion': 'continuous',
          'stride_m': 0.04, 'map_family': 'corridors', 'steps_per_episode': 200,
          'sonar_hold_scans': 3, 'sonar_hold_below_m': 1.0, 'sonar_contact_below_m': 0.1,
          'fusion': 'fql', 'alpha0': 0.05, 'epsilon0': 0.02, 'gamma': 0.95, 'clock': 'episode',
          'active_threshold': 0.001, 'fuzzy_reward': True, 'collision_penalty': -1000.0,
          'turn_cost': 10.0, 'new_cell_reward': 10.0, 'seed': 3, 'version': '0.1.0'}


def test_the_seeds_train_by_the_recipe_the_table_carries(tmp_path):
    save_q_table(tmp_path / 't.yaml', [[0.0] * 3] * 27, recipe=RECIPE)
    world, agent, hold = recipe(tmp_path / 't.yaml')
    assert (world.map_family, world.cone_deg, world.motion, world.steps_per_episode) == \
        ('corridors', 30.0, 'continuous', 200)
    assert (world.reward.collision_penalty, world.reward.turn_cost,
            world.reward.new_cell_reward) == (-1000.0, 10.0, 10.0)
    assert (agent.fusion, agent.gamma, agent.clock) == ('fql', 0.95, 'episode')
    assert (hold.hold_scans, hold.contact_below_m) == (3, 0.1)


def test_a_table_without_a_recipe_is_refused_by_name(tmp_path):
    save_q_table(tmp_path / 'old.yaml', [[0.0] * 3] * 27)
    with pytest.raises(SystemExit, match='old.yaml has no recipe'):
        recipe(tmp_path / 'old.yaml')


def test_a_fusions_policy_crosses_into_the_worker_processes():
    import pickle

    import numpy as np

    from fql_policy.indoor_report import greedy
    policy = pickle.loads(pickle.dumps(greedy('crisp')))(np.zeros((27, 3)))
    assert policy.fusion == 'crisp'


def test_the_report_runs_the_shipped_table_the_main_jobs_seeds_and_both_baselines(tmp_path):
    from argparse import Namespace

    from fql_policy.indoor_report import policy_sets
    tables = []
    for k in range(2):
        tables.append(tmp_path / f't{k}.yaml')
        save_q_table(tables[-1], [[float(k)] * 3] * 27, recipe=RECIPE)
    args = Namespace(fusions=None, tables=tables, table=tables[0], seeds=10, episodes=1)
    sets = {label: (modes, len(items)) for label, modes, _, items in policy_sets(args)}
    assert sets == {'shipped table': (('plain', 'alone', 'robot'), 1),
                    'main job, 2 seeds': (('alone', 'robot'), 2),
                    'fuzzy baseline': (('alone',), 1), 'random baseline': (('alone',), 1)}
