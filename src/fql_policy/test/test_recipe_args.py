"""The -p arguments that the start scripts take from a table's recipe."""

import numpy as np

from fql_policy.qtable import save_q_table
from fql_policy.recipe import SIM_KEYS, main, robot_filter_args, sim_args


def table(path, **recipe):
    save_q_table(path, np.zeros((27, 3)), recipe=recipe, episodes=1, steps=1)
    return path


def test_a_shape_table_gives_the_sim_its_world_at_the_nominal_sonar(tmp_path):
    path = table(tmp_path / 'q.yaml', world='shapes', sonar_box=True, echo_edge_m=0.5,
                 calibration_path='', map_family='rooms', new_map_on_reset=True,
                 sonar_preset='hc_sr04', motion='continuous', stride_m=0.04,
                 box_edge_m=[0.0, 1.0], sonar_hold_scans=3, gamma=0.9)
    # The box, the preset's own numbers and the learner's settings are not the sim's.
    assert sim_args(path) == ['world:=shapes', 'echo_edge_m:=0.5', "calibration_path:=''",
                              'sonar_preset:=hc_sr04', 'motion:=continuous',
                              'map_family:=rooms', 'new_map_on_reset:=true']
    assert robot_filter_args(path) == ['sonar_hold_scans:=3', 'sonar_hold_below_m:=1.0']


def test_a_table_without_a_recipe_or_unreadable_gives_the_sim_nothing(tmp_path):
    assert sim_args(table(tmp_path / 'plain.yaml')) == []
    broken = tmp_path / 'broken.yaml'
    broken.write_text('learner: [')
    assert sim_args(broken) == []  # the learner refuses it, by name, when it starts


def test_every_key_given_to_the_sim_is_one_it_declares():
    from fql_sim.sim_node import PARAMS, model_params

    declared = {p.name for p in PARAMS + model_params('shapes')}
    assert set(SIM_KEYS) <= declared, set(SIM_KEYS) - declared


def test_the_command_prints_one_argument_a_line(tmp_path, capsys):
    path = table(tmp_path / 'q.yaml', world='grid', map_family='corridors')
    main(['--sim', str(path)])
    assert capsys.readouterr().out == 'world:=grid\nmap_family:=corridors\n'
