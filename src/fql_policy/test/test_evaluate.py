from pathlib import Path

import numpy as np
import pytest

from fql_policy.evaluate import EVAL_SEED, run_episodes
from fql_policy.policies import Greedy, greedy
from fql_sim.config import WorldConfig
from fql_sim.maps import make_map


@pytest.mark.parametrize('fusion', ['fql', 'paper', 'crisp'])
@pytest.mark.parametrize('per_world', [False, True])
def test_compiled_greedy_episodes_give_the_stepped_loops_numbers(fusion, per_world):
    n = 24
    rng = np.random.default_rng(3)
    # Tables that go forward more often than not: episodes that reach new cells.
    q = rng.normal(size=(n, 27, 3) if per_world else (27, 3))
    q[..., 0] += 0.8
    cfg = WorldConfig(steps_per_episode=150, turn_deg=30.0)
    seeds = [EVAL_SEED + k for k in range(n)]
    compiled, path = run_episodes(Greedy(q, fusion), cfg, seeds, np.random.default_rng(0))
    stepped, stepped_path = run_episodes(lambda phi, _: greedy(q, fusion, phi), cfg, seeds,
                                         np.random.default_rng(0))
    assert path == stepped_path and len(path) > 20
    for key in stepped:
        assert np.array_equal(compiled[key], stepped[key]), key
    assert compiled['collided'].any() and not compiled['collided'].all()
    assert compiled['cells'].max() > 10


def test_compiled_episodes_on_shared_maps_stop_at_the_horizon():
    cfg = WorldConfig(steps_per_episode=60)
    maps = [make_map(cfg, np.random.default_rng(5))] * 3
    spin = np.zeros((27, 3))
    spin[:, 1] = 1.0  # always left: never collides
    result, path = run_episodes(Greedy(spin, 'fql'), cfg, [1, 2, 3], np.random.default_rng(0),
                                maps=maps)
    assert result['steps'].tolist() == [60, 60, 60]
    assert not result['collided'].any() and result['forward'].sum() == 0
    assert result['cells'].tolist() == [1, 1, 1] and len(path) == 61


def test_an_unknown_fusion_is_refused():
    with pytest.raises(ValueError, match='unknown fusion'):
        Greedy(np.zeros((27, 3)), 'fuzzy')


def test_on_chair_legs_the_memory_fed_table_survives_longer_than_the_held_one():
    from pathlib import Path

    from fql_policy.policies import committed
    from fql_policy.qtable import load_q_table
    from fql_sim.motion import motion
    from fql_sim.sonar import preset
    from fql_sonar.sonar_filter import FilterConfig
    from fql_sonar.sonar_memory import MemoryConfig

    q, _ = load_q_table(Path(__file__).parents[3] / 'params' / 'q_table.yaml')
    cfg = WorldConfig(**preset('hc_sr04'), **motion('continuous'), steps_per_episode=1000,
                      map_family='pillars')
    seeds = [EVAL_SEED + k for k in range(60)]
    held = FilterConfig(hold_scans=3, contact_below_m=0.1)
    runs = {name: run_episodes(committed(Greedy(q, 'fql')), cfg, seeds, np.random.default_rng(0),
                               sonar_filter=held, memory=memory)[0]
            for name, memory in (('held', None), ('memory', MemoryConfig()))}
    assert runs['memory']['steps'].mean() > runs['held']['steps'].mean()
    assert runs['memory']['collided'].sum() < runs['held']['collided'].sum()


def test_the_memory_needs_continuous_motion():
    from fql_sonar.sonar_memory import MemoryConfig

    with pytest.raises(ValueError, match='continuous motion'):
        run_episodes(lambda phi, _: np.zeros(len(phi), dtype=int), WorldConfig(), [0],
                     np.random.default_rng(0), memory=MemoryConfig())


def test_the_memory_figure_draws_what_the_memory_kept(tmp_path):
    from fql_policy.memory_figure import main, record

    table = Path(__file__).parents[3] / 'params' / 'q_table.yaml'
    path, echoes, kept, grid, _ = record(table, 'rooms', EVAL_SEED, 60)
    assert len(path) == 60 and len(echoes) > 30 and 0 < len(kept) <= len(echoes)
    main([str(tmp_path / 'm.png'), '--steps', '20', '--table', str(table)])
    assert (tmp_path / 'm.png').read_bytes()[:4] == b'\x89PNG'


def test_a_table_is_evaluated_by_its_recipe_unless_an_option_says_otherwise(tmp_path, capsys):
    import json

    from fql_policy.evaluate import main
    from fql_policy.qtable import save_q_table

    table = tmp_path / 'q.yaml'
    q = np.zeros((27, 3))
    q[:, 0] = 1.0  # always forward: figures that depend on the world
    save_q_table(table, q, recipe={'sonar_preset': 'hc_sr04', 'motion': 'continuous',
                                   'sonar_hold_scans': 3, 'commit_turns': True},
                 fusion='fql', episodes=1, steps=1)

    def figures(*options):
        main(['--table', str(table), '--json', '--episodes', '20', *options])
        out, err = capsys.readouterr()
        return json.loads(out), err

    by_recipe, said = figures()
    by_hand, _ = figures('--sonar-preset', 'hc_sr04', '--motion', 'continuous',
                         '--hold-scans', '3', '--commit-turns')
    assert by_recipe == by_hand
    assert said.startswith(f'evaluate: from the recipe of {table}: sonar_preset hc_sr04, '
                           'motion continuous')
    overridden, _ = figures('--no-commit-turns', '--sonar-preset', 'ideal')
    assert (overridden['commit_turns'], overridden['sonar']) == (False, 'ideal')
    assert overridden['motion'] == 'continuous' and overridden['hold_scans'] == 3


def test_a_table_without_a_recipe_is_evaluated_by_the_options_and_says_so(tmp_path, capsys):
    from fql_policy.evaluate import main
    from fql_policy.qtable import save_q_table

    table = tmp_path / 'old.yaml'
    save_q_table(table, np.ones((27, 3)), fusion='fql', episodes=1, steps=1)
    text = [line for line in table.read_text().splitlines()
            if not line.strip().startswith(('table_format', 'digest'))]
    table.write_text('\n'.join(text) + '\n')
    main(['--table', str(table), '--json', '--episodes', '5'])
    assert 'has no recipe (written before table_format 2)' in capsys.readouterr().err


def test_every_setting_of_the_world_and_the_input_a_recipe_holds_has_an_evaluate_option():
    from fql_policy.cli import RECIPE_DESTS
    from fql_policy.evaluate import parse_args
    from fql_policy.recipe import INPUT_KEYS, WORLD_KEYS

    args = vars(parse_args(['--baseline', 'fuzzy']))
    # Evaluation runs one map an episode, at the nominal sonar (--sonar-box: and its corners,
    # the recipe's box_* keys, not the file it was read from, which may be gone).
    evaluated = set(WORLD_KEYS + INPUT_KEYS) - {'new_map_on_reset', 'sonar_box', 'sonar_box_path'}
    assert evaluated <= set(RECIPE_DESTS)
    assert all(RECIPE_DESTS[k] in args for k in evaluated)


@pytest.mark.parametrize('with_memory', [False, True])
def test_the_animated_episode_is_the_evaluated_first_episode(with_memory):
    from fql_policy.animate import record
    from fql_policy.policies import committed
    from fql_sim.config import ROBOT_WORLD, make_world
    from fql_sonar.sonar_filter import ROBOT_FILTER
    from fql_sonar.sonar_memory import MemoryConfig

    cfg = make_world(**ROBOT_WORLD, steps_per_episode=300, map_family='rooms')
    q = np.zeros((27, 3))
    q[:, 0], q[:9, 2] = 1.0, 2.0  # forward, but right when the left is near: it may hit
    memory = MemoryConfig() if with_memory else None
    seed = EVAL_SEED + 3
    result = run_episodes(committed(Greedy(q, 'fql')), cfg, [seed], np.random.default_rng(0),
                          sonar_filter=ROBOT_FILTER, memory=memory)[0]
    _, poses, readings, collided = record(committed(Greedy(q, 'fql')), cfg, seed,
                                          np.random.default_rng(0), ROBOT_FILTER, memory)
    assert len(poses) - 1 == result['steps'][0] and collided == result['collided'][0]
    assert len(readings) == len(poses)


def corridor_table(tmp_path):
    from fql_policy.qtable import save_q_table

    table = tmp_path / 'q.yaml'
    save_q_table(table, np.tile([1.0, 0.0, 0.0], (27, 1)), fusion='fql', episodes=1, steps=1,
                 recipe={'sonar_preset': 'hc_sr04', 'motion': 'continuous',
                         'map_family': 'corridors', 'clusters': 8})
    return table


@pytest.mark.parametrize(('options', 'message'), [
    # The recipe chose the family, which the option does not change.
    (['--clusters', '14'], '--clusters is read only with map family blobs and no --map, and '
                           'this run has map family corridors (from the recipe of'),
    (['--density', '0.3', '--map-family', 'rooms'], 'this run has map family rooms'),
    (['--memory-keep', '2.0'], '--memory-keep is read only with --memory, and this run has '
                               'no --memory'),
])
def test_an_option_the_world_does_not_read_is_refused_naming_both(tmp_path, capsys, options,
                                                                 message):
    from fql_policy.evaluate import main

    with pytest.raises(SystemExit) as end:
        main(['--table', str(corridor_table(tmp_path)), '--episodes', '2', *options])
    assert end.value.code == 2
    assert message in capsys.readouterr().err


def test_an_option_that_replaces_the_recipes_value_wins_and_says_so(tmp_path, capsys):
    from fql_policy.evaluate import main

    main(['--table', str(corridor_table(tmp_path)), '--episodes', '2', '--json',
          '--map-family', 'blobs', '--clusters', '14'])
    err = capsys.readouterr().err
    assert 'evaluate: --map-family blobs as given, not the recipe\'s corridors' in err
    assert 'evaluate: --clusters 14 as given, not the recipe\'s 8' in err


def test_train_refuses_an_option_its_world_does_not_read(tmp_path, capsys):
    from fql_policy.train import main

    with pytest.raises(SystemExit) as end:
        main(['--map-family', 'pillars', '--clusters', '3', '--episodes', '1',
              '--out', str(tmp_path / 'q.yaml')])
    assert end.value.code == 2 and not (tmp_path / 'q.yaml').exists()
    assert '--clusters is read only with map family blobs' in capsys.readouterr().err


def test_a_table_runs_as_its_run_map_says_and_turning_a_part_off_is_reported(tmp_path, capsys):
    import json

    from fql_policy.evaluate import main
    from fql_policy.qtable import save_q_table

    table = tmp_path / 'q.yaml'
    save_q_table(table, np.ones((27, 3)), recipe={'sonar_preset': 'hc_sr04',
                                                  'motion': 'continuous'},
                 run={'sonar_memory': True, 'commit_turns': True}, fusion='fql', episodes=1,
                 steps=1)

    def figures(*options):
        main(['--table', str(table), '--json', '--episodes', '10', '--steps-per-episode',
              '50', *options])
        out, err = capsys.readouterr()
        return json.loads(out), err

    as_filed, said = figures()
    assert (as_filed['memory'], as_filed['commit_turns']) == (True, True)
    assert f'from the run map of {table}: memory True' in said
    bare, said = figures('--no-memory')
    assert (bare['memory'], bare['commit_turns']) == (False, True)
    assert '--no-memory as given: the table runs with sonar_memory (its run map)' in said


def test_shape_world_episodes_end_as_they_would_with_ended_worlds_stepping_on():
    from fql_policy.policies import committed
    from fql_sim.config import make_world
    from fql_sim.shape_world import robot_as_built, shape_worlds
    from fql_sonar.sonar_memory import MemoryConfig
    config = make_world('hc_sr04', 'continuous', map_family='pillars', cell_m=0.15,
                        steps_per_episode=300)
    q = np.random.default_rng(2).normal(size=(27, 3))
    robot = robot_as_built()

    def run(retiring):
        def make(config, seeds, maps=None):
            world = shape_worlds(config, seeds, robot, maps)
            if not retiring:
                world.retire = None  # the loop then steps and restarts ended worlds
            return world
        return run_episodes(committed(Greedy(q, 'fql')), config,
                            [EVAL_SEED + k for k in range(24)], np.random.default_rng(0),
                            memory=MemoryConfig(), make=make)[0]
    retired, stepped = run(True), run(False)
    assert retired['collided'].any() and not retired['collided'].all()
    for key in ('steps', 'collided', 'forward', 'cells'):
        assert np.array_equal(retired[key], stepped[key]), key
