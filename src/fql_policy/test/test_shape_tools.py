"""The tools in the shape world: --world shapes, its options under the one option rule,
the sonar box in training and in `evaluate --sonar-box`, and a recipe that records it."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from fql_policy import evaluate
from fql_policy.qtable import load_q_table
from fql_policy.recipe import BOX_KEYS, check_recipe
from fql_policy.train import main as train
from fql_sim import echoes


def run_evaluate(capsys, *argv):
    evaluate.main(['--json', '--episodes', '4', '--steps-per-episode', '30', *argv])
    out = capsys.readouterr()
    return json.loads(out.out), out.err


@pytest.mark.parametrize('argv, says', [
    (['--echo-plane-deg', '25'], '--echo-plane-deg is read only with --world shapes'),
    (['--world', 'shapes', '--cone-deg', '20'], '--cone-deg is read only with --world grid'),
    (['--sonar-box'], '--sonar-box is read only with --world shapes'),
    (['--calibration', 'mine.yaml'], '--calibration is read only with --world shapes'),
    (['--world', 'shapes', '--motion', 'grid'], 'walks the gait'),
    (['--world', 'shapes', '--echo-plane-deg', '200'], 'plane_deg must be in [0.0, 90.0]'),
    (['--world', 'shapes', '--echo-edge-m', '-1'], 'edge_m must be in [0.0, 10.0]'),
])
def test_an_option_the_world_does_not_read_is_refused_naming_both(capsys, argv, says):
    with pytest.raises(SystemExit) as stop:
        run_evaluate(capsys, '--baseline', 'fuzzy', *argv)
    assert stop.value.code == 2 and says in capsys.readouterr().err


def test_the_shape_world_runs_the_robots_sonar_and_gait_and_reads_its_echo_options(capsys):
    figures, _ = run_evaluate(capsys, '--baseline', 'fuzzy', '--world', 'shapes',
                              '--map-family', 'rooms')
    assert (figures['world'], figures['sonar'], figures['motion']) == (
        'shapes', 'hc_sr04', 'continuous')
    deaf, _ = run_evaluate(capsys, '--baseline', 'fuzzy', '--world', 'shapes', '--map-family',
                           'rooms', '--echo-plane-deg', '0', '--echo-beam-deg', '0',
                           '--echo-edge-m', '0', '--echo-cylinder-m', '0')
    assert deaf != figures  # walls, corners, edges and legs all silent: another walk
    from fql_policy.cli import echo_model
    wide = echo_model(evaluate.parse_args(['--baseline', 'fuzzy', '--world', 'shapes',
                                           '--echo-plane-deg', '30']))
    assert wide.plane_limit_deg(3.0) == pytest.approx(33.5)  # the curve moved, not cut


# The box with all but the beam and edges measured to their nominal values: 4 corners.
TWO_OPEN = ''.join(f'{name}: {{low: {value}, high: {value}, why: measured}}\n' for name, value in
                   (('plane_deg', 20.0), ('cylinder_m', 2.3), ('dropout', 0.02),
                    ('contact_loss', 0.5)))


def test_sonar_box_names_the_corner_it_found_worst(tmp_path, capsys):
    box = tmp_path / 'box.yaml'
    box.write_text(TWO_OPEN)
    figures, err = run_evaluate(capsys, '--baseline', 'fuzzy', '--world', 'shapes',
                                '--map-family', 'pillars', '--sonar-box', '--sonar-box-file',
                                str(box))
    lines = [line for line in err.splitlines() if line.startswith('evaluate: corner')]
    assert len(lines) == 4
    survival = [float(line.split('survival ')[1].split(',')[0]) for line in lines]
    worst = figures['worst_corner']
    assert worst['survival_rate'] == pytest.approx(min(survival), abs=1e-3)
    named = evaluate._named(worst['corner'])
    assert any(named in line and f'survival {min(survival):.3f}' in line for line in lines)
    assert worst['corner']['plane_deg'] == 20.0  # the measured numbers stay put


def test_a_table_trained_on_a_measured_box_records_it_and_is_judged_on_it(tmp_path, capsys):
    box, out = tmp_path / 'box.yaml', tmp_path / 'q.yaml'
    box.write_text(TWO_OPEN + 'edge_m: {low: 0.2, high: 0.6, why: measured on 3 boxes}\n')
    train(['--world', 'shapes', '--sonar-box', '--sonar-box-file', str(box), '--map-family',
           'rooms', '--episodes', '2', '--steps-per-episode', '20', '--out', str(out),
           '--quiet'])
    capsys.readouterr()
    recipe = load_q_table(out)[1]['recipe']
    assert recipe['sonar_box_path'] == str(box) and recipe['box_edge_m'] == [0.2, 0.6]
    assert recipe['box_plane_deg'] == [20.0, 20.0] and recipe['box_beam_deg'] == [10.0, 25.0]
    check_recipe(recipe)
    box.unlink()  # judged on the ranges its recipe keeps, not on the file
    figures, err = run_evaluate(capsys, '--table', str(out), '--sonar-box')
    lines = [line for line in err.splitlines() if line.startswith('evaluate: corner')]
    assert len(lines) == 4 and f'the sonar box of the recipe of {out}' in err
    assert figures['worst_corner']['corner']['edge_m'] in (0.2, 0.6)


@pytest.mark.parametrize('argv, says', [
    (['--sonar-box-file', 'box.yaml'], '--sonar-box-file is read only with --sonar-box'),
    (['--sonar-box', '--sonar-box-file', 'box.yaml'],
     r"the nominal edge_m 0.5 lies outside the sonar box's \[0.1, 0.3\]"),
    (['--sonar-box', '--sonar-box-file', 'none.yaml'], 'cannot read sonar box none.yaml'),
])
def test_a_box_file_the_run_cannot_use_is_refused(tmp_path, capsys, monkeypatch, argv, says):
    monkeypatch.chdir(tmp_path)
    (tmp_path / 'box.yaml').write_text('edge_m: {low: 0.1, high: 0.3, why: measured}\n')
    for tool in (evaluate.main, train):
        with pytest.raises(SystemExit) as stop:
            tool(['--world', 'shapes', '--map-family', 'rooms', '--episodes', '2',
                  '--steps-per-episode', '10', *argv] +
                 (['--baseline', 'fuzzy'] if tool is evaluate.main else ['--out', 'q.yaml']))
        assert stop.value.code != 0
        err = capsys.readouterr().err + str(stop.value.code)
        assert re.search(says, err), err
    assert not (tmp_path / 'q.yaml').exists()


def test_a_table_trained_across_the_box_records_it_and_the_recipe_round_trips(tmp_path,
                                                                               capsys):
    out = tmp_path / 'q.yaml'
    train(['--world', 'shapes', '--sonar-box', '--map-family', 'rooms', '--episodes', '3',
           '--steps-per-episode', '20', '--out', str(out), '--quiet'])
    capsys.readouterr()  # train's last line
    recipe = load_q_table(out)[1]['recipe']
    assert recipe['world'] == 'shapes' and recipe['sonar_box'] is True
    assert {k: tuple(recipe[k]) for k in BOX_KEYS} == {
        f'box_{k}': (low, high) for k, (low, _, high, _) in echoes.SONAR_BOX.items()}
    check_recipe(recipe)
    figures, err = run_evaluate(capsys, '--table', str(out))
    assert figures['world'] == 'shapes' and 'world shapes' in err  # taken from the recipe
    for bad in ([30.0, 18.0], [1.0], ['a', 'b']):
        with pytest.raises(ValueError, match='box_plane_deg must be'):
            check_recipe({**recipe, 'box_plane_deg': bad})


def test_a_calibration_of_ones_own_robot_is_trained_on_recorded_and_found_again(tmp_path,
                                                                                capsys):
    import yaml

    from cr6_driver.kinematics import default_calibration
    from fql_policy.cli import batch_maker
    from fql_sim.config import make_world

    doc = yaml.safe_load(Path(default_calibration()).read_text())
    doc['sonar_mounts']['left']['yaw'], doc['sonar_mounts']['right']['yaw'] = 70.0, -70.0
    mine = tmp_path / 'mine.yaml'
    mine.write_text(yaml.safe_dump(doc))
    args = evaluate.parse_args(['--baseline', 'fuzzy', '--world', 'shapes', '--calibration',
                                str(mine)])
    world = batch_maker(args)(make_world('hc_sr04', 'continuous', map_family='rooms'), [1])
    assert world.mounts[:, 2].tolist() == [70.0, 0.0, -70.0]
    out = tmp_path / 'q.yaml'
    train(['--world', 'shapes', '--calibration', str(mine), '--map-family', 'rooms',
           '--episodes', '2', '--steps-per-episode', '20', '--out', str(out), '--quiet'])
    capsys.readouterr()
    assert load_q_table(out)[1]['recipe']['calibration_path'] == str(mine)
    _, err = run_evaluate(capsys, '--table', str(out))
    assert f'calibration_path {mine}' in err  # taken from the recipe
    mine.unlink()
    with pytest.raises(SystemExit) as stop:
        run_evaluate(capsys, '--table', str(out))
    assert stop.value.code == 2 and f'cannot read calibration {mine}' in capsys.readouterr().err
    with pytest.raises(SystemExit, match=f'train: cannot read calibration {mine}'):
        train(['--world', 'shapes', '--calibration', str(mine), '--out', str(out)])


def test_training_draws_each_episode_within_the_box():
    from fql_sim.config import make_world
    from fql_sim.shape_world import ShapeWorld, robot_as_built

    config = make_world('hc_sr04', 'continuous', map_family='rooms', steps_per_episode=2)
    world = ShapeWorld(config, robot_as_built(), seed=4, box=echoes.SONAR_BOX)
    drawn = []
    for _ in range(20):
        world.reset()
        drawn.append((world.batch.params[0, 0], world.batch.dropout[0]))
    plane, loss = np.array(drawn).T
    assert 18.0 <= plane.min() < plane.max() <= 30.0 and len(set(plane)) == 20
    assert 0.0 <= loss.min() < loss.max() <= 0.1


def test_an_example_ros_map_runs_in_the_shape_world_and_is_named_in_the_figures(capsys):
    office = Path(__file__).resolve().parents[2] / 'fql_sim' / 'maps' / 'office.yaml'
    figures, _ = run_evaluate(capsys, '--baseline', 'fuzzy', '--world', 'shapes', '--map',
                              str(office))
    assert figures['map'] == str(office) and 'map_family' not in figures
    assert figures['episodes'] == 4


@pytest.mark.parametrize('tool', ['evaluate', 'train_batch', 'table_search'])
def test_a_map_that_cannot_be_read_is_refused_before_any_work(tmp_path, capsys, tool):
    import importlib

    (tmp_path / 'room.yaml').write_text('image: gone.pgm\nresolution: 0.05\n'
                                        'origin: [0.0, 0.0, 0.0]\n')
    argv = ['--world', 'shapes', '--map', str(tmp_path / 'room.yaml')]
    argv += ['--baseline', 'fuzzy'] if tool == 'evaluate' else ['--out', str(tmp_path / 'q.yaml')]
    with pytest.raises(SystemExit) as stop:
        importlib.import_module(f'fql_policy.{tool}').main(argv)
    code = stop.value.code  # evaluate exits 2 and prints; the trainers exit with the message
    said = code if isinstance(code, str) else capsys.readouterr().err
    assert code not in (0, None)
    assert f'cannot read map {tmp_path / "room.yaml"}: cannot read map image' in said
    assert not (tmp_path / 'q.yaml').exists()
