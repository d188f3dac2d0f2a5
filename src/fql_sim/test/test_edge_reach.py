import math

import numpy as np
import pytest
import yaml

from fql_sim import edge_reach
from fql_sim.echoes import EchoModel, echo, load_sonar_box
from fql_sim.edge_reach import approaches, box_entry, nearest_run
from fql_sim.shapes import shapes

INF = np.inf


def reach(r, **rule):
    run = nearest_run(r, **rule)
    return None if run is None else float(np.asarray(r)[run[0]])


def test_the_reach_is_where_the_nearest_steady_run_of_echoes_began():
    # The wall behind at 2.5 m, then the corner from 0.52 m on, one echo lost on the way,
    # then a touch: a short reading, a stray long one, one too close.
    r = [2.5, 2.48, 2.46, 2.44, 2.42, INF, 0.52, 0.50, INF, 0.48, 0.46, 0.44, 0.42, 0.05,
         0.57, -INF]
    assert reach(r) == 0.52
    assert reach(r, steady=8) is None  # seven readings make the corner's run
    assert reach([0.6, INF, INF, INF, 0.5, 0.48, 0.46, 0.44, 0.42]) == 0.5  # gap 2
    assert reach([0.6, INF, INF, 0.5, 0.48, 0.46, 0.44, 0.42]) == 0.6
    assert reach([0.5, 0.3, 0.48, 0.46, 0.44, 0.42, 0.40]) == 0.5  # 0.3 is crosstalk
    assert reach([0.5, 0.3, 0.2, 0.1, 0.48, 0.46, 0.44, 0.42, 0.40]) == 0.48  # three are not
    assert reach([INF, INF, -INF]) is None


def test_each_stretch_of_forward_commands_is_one_approach():
    cmd_t = np.array([1.0, 3.0, 4.0, 5.0, 6.0, 8.0])
    x = np.array([0.1, 0.0, 0.1, 0.1, 0.1, 0.0])
    z = np.array([0.0, 0.0, 0.5, 0.0, 0.0, 0.0])  # a turn at 4 s is no approach
    t = np.arange(0.5, 9.0, 0.5)
    found = approaches(t, cmd_t, x, z, hold_s=math.inf)
    assert [t[k].tolist() for k in found] == [[1.0, 1.5, 2.0, 2.5],
                                              [5.0, 5.5, 6.0, 6.5, 7.0, 7.5]]
    # Half a second after its last command the driver stands: no more approach.
    assert [t[k].tolist() for k in approaches(t, cmd_t, x, z)] == [[1.0, 1.5],
                                                                   [5.0, 5.5, 6.0, 6.5]]
    assert [k.tolist() for k in approaches(t[:3], np.array([]), x[:0], z[:0])] == [[0, 1, 2]]


def walk_at_a_corner(model, rng=None, dropout=0.0):
    """The front sonar's readings walking from 2 m to 0.12 m of a 30 cm box's corner, 2 cm a ping,
    a wall 1.5 m behind the box."""
    half = 0.15 * math.sqrt(2)
    box = [(2.0, 0.0), (2.0 + half, half), (2.0 + 2 * half, 0.0), (2.0 + half, -half)]
    scene = shapes(segments=[(4.0, -2.0, 4.0, 2.0)], polygons=[box])
    out = [echo(scene, model, x, 0.0, 0.0)[0] for x in np.arange(0.0, 1.9, 0.02)]
    if rng is not None:
        out = [INF if rng.random() < dropout else r for r in out]
    return out


@pytest.mark.parametrize('edge_m', [0.3, 0.6, 1.0])
def test_the_reach_of_a_simulated_walk_is_the_models_edge_range(edge_m):
    readings = walk_at_a_corner(EchoModel(edge_m=edge_m))
    assert readings[0] == INF  # the box hides the wall, and its faces send nothing back
    assert reach(readings) == pytest.approx(edge_m, abs=0.021)
    lossy = walk_at_a_corner(EchoModel(edge_m=edge_m), np.random.default_rng(3), 0.1)
    assert reach(lossy) == pytest.approx(edge_m, abs=0.061)


@pytest.mark.parametrize('edge_m', [0.3, 0.6, 1.0])
def test_the_cr6_as_built_walking_at_a_corner_measures_the_edge_range(edge_m):
    # Its gait, its front sonar's mount, the HC-SR04's noise, loss and crosstalk, and
    # the touch at the end: each walk's reach within 3 cm of the model's.
    from fql_sim.config import ROBOT_WORLD, make_world
    from fql_sim.shape_world import SHAPE_CELL_M, ShapeWorld, robot_as_built

    half = 0.2 * math.sqrt(2)
    box = [(3.0, 0.0), (3.0 + half, half), (3.0 + 2 * half, 0.0), (3.0 + half, -half)]
    room = [(-1, -2, 5, -2), (5, -2, 5, 2), (5, 2, -1, 2), (-1, 2, -1, -2)]
    cfg = make_world(**ROBOT_WORLD, cell_m=SHAPE_CELL_M, steps_per_episode=400)
    reaches = []
    for seed in range(4):
        world = ShapeWorld(cfg, robot_as_built(), scene=shapes(room, polygons=[box]),
                           starts=[(0.5, 0.0)], seed=seed, echo_model=EchoModel(edge_m=edge_m))
        world.reset(seed=seed)
        world.place(np.array([0.5, 0.0, 0.0]))
        front, ended = [], False
        while not ended:
            obs, _, ended, _, _ = world.step(0)
            front.append(obs[1])
        reaches.append(reach(front))
    assert reaches == pytest.approx([edge_m] * 4, abs=0.03)


def row(reach_m, from_start=False):
    return {'bag': 'a', 'readings': 9, 'reach_m': reach_m, 'from_start': from_start}


def test_a_silent_edge_is_not_heard_and_gives_no_box():
    assert reach(walk_at_a_corner(EchoModel(edge_m=0.0))) is None
    with pytest.raises(ValueError, match='none of 2 approaches .* walk nearer'):
        box_entry([row(None), row(None)])


def test_an_approach_not_heard_puts_the_low_end_at_zero():
    heard = box_entry([row(0.42), row(0.55)])
    assert (heard['low'], heard['high']) == (0.42, 0.55)
    partly = box_entry([row(0.42), row(None)])
    assert (partly['low'], partly['high']) == (0.0, 0.42)
    assert '1 not heard' in partly['why']


def test_an_echo_from_the_first_reading_on_is_left_out():
    # Walking at a wall: heard from the start, so it tells nothing of how far edges echo.
    assert box_entry([row(0.42), row(3.1, True)]) == {
        'low': 0.42, 'high': 0.42,
        'why': 'edge_reach: heard out to 0.42-0.42 m in 1 of 2 approaches at a box corner; '
               '1 heard from the start, left out'}
    with pytest.raises(ValueError, match='a wall, or a start too near'):
        box_entry([row(3.1, True)])


def test_bags_of_walks_at_a_corner_set_the_boxs_edge_and_keep_the_rest(tmp_path, write_bag,
                                                                        capsys):
    for name, edge_m in (('a', 0.35), ('b', 0.45)):
        front = walk_at_a_corner(EchoModel(edge_m=edge_m))
        times = 1.0 + np.arange(len(front)) * 0.1
        still = [(t, 2.0) for t in times]
        write_bag(tmp_path / name, {'left': still, 'front': list(zip(times, front, strict=True)),
                                    'right': still},
                  [(0.5, 0.0), *((t, 0.05) for t in times), (times[-1] + 0.05, 0.0)])
    box = tmp_path / 'box.yaml'
    box.write_text('dropout: {low: 0.01, high: 0.01, why: "sonar_stats, 2 h"}\n')
    edge_reach.main([str(tmp_path / 'a'), str(tmp_path / 'b'), '--box', str(box),
                     '--plot', str(tmp_path / 'corner.png')])
    assert (tmp_path / 'corner.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    out = capsys.readouterr().out
    assert 'approach 1:' in out and 'heard from 0.34 m' in out and 'approach 2:' in out
    measured = load_sonar_box(box)
    assert measured['edge_m'][0] == pytest.approx(0.35, abs=0.021)
    assert measured['edge_m'][2] == pytest.approx(0.45, abs=0.021)
    assert measured['dropout'][:1] == (0.01,)
    assert 'edge_reach: heard out to' in yaml.safe_load(box.read_text())['edge_m']['why']


def test_a_bag_where_the_robot_never_walked_forward_says_so(tmp_path, write_bag):
    write_bag(tmp_path / 'a', {'front': [(0.0, 1.0), (0.1, 1.0)]}, [(0.0, 0.0, 0.3)])
    with pytest.raises(SystemExit, match='no forward stretch'):
        edge_reach.main([str(tmp_path / 'a')])


def test_a_box_file_that_is_no_mapping_is_left_as_it_was(tmp_path, write_bag):
    front = walk_at_a_corner(EchoModel(edge_m=0.5))
    write_bag(tmp_path / 'a', {'front': [(k * 0.1, r) for k, r in enumerate(front)]})
    box = tmp_path / 'box.yaml'
    box.write_text('- a list\n')
    with pytest.raises(SystemExit, match='need a mapping'):
        edge_reach.main([str(tmp_path / 'a'), '--box', str(box)])
    assert box.read_text() == '- a list\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ['a', 'box.yaml']


def test_a_walk_at_a_wall_is_refused_with_how_to_set_the_corner_up(tmp_path, write_bag,
                                                                   capsys):
    write_bag(tmp_path / 'a', {'front': [(k * 0.1, 2.0 - 0.02 * k) for k in range(60)]},
              [(k * 0.1, 0.05) for k in range(60)])
    with pytest.raises(SystemExit, match='is a wall, or a start too near'):
        edge_reach.main([str(tmp_path / 'a')])
    assert 'heard from 2.00 m (from the start: left out)' in capsys.readouterr().out


def test_a_plot_that_cannot_be_written_says_so_and_leaves_the_box(tmp_path, write_bag):
    front = walk_at_a_corner(EchoModel(edge_m=0.5))
    write_bag(tmp_path / 'a', {'front': [(k * 0.1, r) for k, r in enumerate(front)]})
    box = tmp_path / 'box.yaml'
    with pytest.raises(SystemExit, match='cannot write the plot .*/no/a.png'):
        edge_reach.main([str(tmp_path / 'a'), '--box', str(box), '--plot',
                         str(tmp_path / 'no' / 'a.png')])
    assert not box.exists()
