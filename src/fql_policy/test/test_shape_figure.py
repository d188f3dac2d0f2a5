import math

import numpy as np
import pytest

from fql_policy.installed import params_file
from fql_policy.robot_run import as_the_robot_runs
from fql_policy.shape_figure import main, record, typical


def test_the_median_survivor_is_drawn_or_the_median_of_all_where_none_survived():
    result = {'steps': np.array([100, 100, 40, 100, 100]),
              'forward': np.array([10, 60, 39, 30, 80]),
              'collided': np.array([False, False, True, False, False])}
    assert typical(result) == 1  # walked 0.1, 0.3, 0.6, 0.8: the upper median, 0.6
    result['collided'][:] = True
    assert typical(result) == 1  # 0.1, 0.3, 0.6, 0.8, 0.975


def test_the_recorded_path_is_each_episode_stride_by_stride_to_its_end():
    world, result = record(as_the_robot_runs(params_file('q_table_shapes.yaml')), 'rooms',
                           steps=60, episodes=4)
    poses = np.array(world.poses)
    assert poses.shape == (61, 4, 3)
    moved = np.hypot(*np.diff(poses[:, :, :2], axis=0).transpose(2, 0, 1))
    assert moved.max() <= world.config.stride_m + 1e-9  # no jump to a new episode's start
    turned = np.abs((np.diff(poses[:, :, 2], axis=0) + math.pi) % (2 * math.pi) - math.pi)
    assert turned.max() <= math.radians(world.config.turn_deg) + 1e-9
    strides = (moved > 1e-9).sum(axis=0)
    stopped = result['forward'] - strides  # a stride into a contact is not taken
    assert ((stopped == 0) | result['collided'] & (stopped == 1)).all() and strides.sum() > 0
    assert world.ended.all()


def test_it_draws_a_family_and_refuses_no_steps_or_a_corrupt_table(tmp_path, capsys):
    out = tmp_path / 'shapes.png'
    main([str(out), '--families', 'pillars', '--steps', '40', '--episodes', '3'])
    assert out.read_bytes()[:4] == b'\x89PNG'
    assert 'pillars: survived' in capsys.readouterr().out
    with pytest.raises(SystemExit) as err:
        main([str(out), '--steps', '0'])
    assert err.value.code == 2
    bad = tmp_path / 'bad.yaml'
    bad.write_text('q_table: [\n')
    with pytest.raises(SystemExit) as err:
        main([str(out), '--table', str(bad)])
    assert err.value.code == 2 and 'cannot read Q-table' in capsys.readouterr().err


def test_a_number_of_the_sonar_box_is_run_where_given_and_refused_outside_it(tmp_path, capsys):
    run = as_the_robot_runs(params_file('q_table_shapes.yaml'))
    world, _ = record(run, 'rooms', steps=5, episodes=2, corner={'edge_m': 0.0})
    assert (world.params[:, 5] == 0.0).all()  # ECHO_FIELDS' edge_m
    nominal, _ = record(run, 'rooms', steps=5, episodes=2)
    assert (nominal.params[:, 5] == 0.5).all()
    for pair, said in (('edge_m=2', 'must lie in the box'), ('foo=1', 'no number of'),
                       ('edge_m=x', 'not a number')):
        with pytest.raises(SystemExit):
            main([str(tmp_path / 'x.png'), '--sonar', pair])
        assert said in capsys.readouterr().err
