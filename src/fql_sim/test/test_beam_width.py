import math

import numpy as np
import pytest
import yaml

from fql_sim import beam_width
from fql_sim.beam_width import box_entry, edge, pole_run
from fql_sim.echoes import load_sonar_box

INF = np.inf


def pass_a_pole(beam_deg, offset=0.3, radius=0.0125, start=2.4, walk=0.04, reach=2.3):
    """The front sonar's readings walking past a pole from `start` m ahead (along the
    axis) until it is beside the sonar: heard within reach m and within the beam."""
    out = []
    for ahead in np.arange(start, -0.1, -walk):
        r = math.hypot(ahead, offset) - radius
        inside = ahead > 0 and math.degrees(math.atan2(offset, ahead)) <= beam_deg
        out.append(r if inside and r <= reach else INF)
    return out


@pytest.mark.parametrize('beam_deg', [10.0, 17.5, 25.0])
def test_the_beams_edge_is_put_half_a_pings_walk_past_the_last_echo(beam_deg):
    r = np.array(pass_a_pole(beam_deg))
    run = pole_run(r)
    assert r[run[0]] == pytest.approx(2.3, abs=0.04)  # the pole's reach: its cylinder_m
    # Pings 4 cm apart: the edge lies within 2 cm of the estimate, along the axis.
    ahead = 0.3 / math.tan(math.radians(beam_deg))
    assert 0.3 / math.tan(math.radians(edge(r, run, 0.3, 0.0125)['beam_deg'])) == \
        pytest.approx(ahead, abs=0.02)


def test_a_wall_heard_to_the_end_is_not_the_pole_but_a_pole_heard_to_the_end_is_refused():
    pole = pass_a_pole(20.0)
    wall = [3.9 - 0.04 * k for k in range(len(pole))]
    both = [min(a, b) for a, b in zip(pole, wall, strict=True)]
    assert pole_run(both) == pole_run(pole)
    with pytest.raises(ValueError, match='walk on until the pole is beside the robot'):
        pole_run(pole[:40])
    assert pole_run([INF] * 20) is None


@pytest.mark.parametrize('beam_deg', [10.0, 20.0, 25.0])
def test_the_cr6_as_built_walking_past_a_pole_measures_the_beam(beam_deg):
    # Its gait, its front sonar's mount, the HC-SR04's noise, loss and crosstalk: each
    # walk within 2 degrees, and the box's high end within 1 of the model's beam.
    from fql_sim.config import ROBOT_WORLD, make_world
    from fql_sim.echoes import EchoModel
    from fql_sim.shape_world import SHAPE_CELL_M, ShapeWorld, robot_as_built
    from fql_sim.shapes import shapes

    room = [(-1, -2, 8, -2), (8, -2, 8, 2), (8, 2, -1, 2), (-1, 2, -1, -2)]
    cfg = make_world(**ROBOT_WORLD, cell_m=SHAPE_CELL_M, steps_per_episode=400)
    rows = []
    for seed in range(4):
        world = ShapeWorld(cfg, robot_as_built(), scene=shapes(room, circles=[(3.0, 0.3, 0.0125)]),
                           starts=[(0.5, 0.0)], seed=seed,
                           echo_model=EchoModel(beam_deg=beam_deg))
        world.reset(seed=seed)
        world.place(np.array([0.5, 0.0, 0.0]))
        front = []
        while world.pose()[0] < 3.3:
            obs, _, ended, _, _ = world.step(0)
            assert not ended
            front.append(obs[1])
        run = pole_run(front)
        rows.append({'beam_deg': edge(np.array(front), run, 0.3, 0.0125)['beam_deg']})
    assert [row['beam_deg'] for row in rows] == pytest.approx([beam_deg] * 4, abs=2.0)
    assert box_entry(rows, 0.3, 0.0125)['high'] == pytest.approx(beam_deg, abs=1.0)


def bag_of(write_bag, path, front, walk_s=0.1):
    times = 1.0 + np.arange(len(front)) * walk_s
    still = [(t, 2.0) for t in times]
    write_bag(path, {'left': still, 'front': list(zip(times, front, strict=True)),
                     'right': still},
              [(0.5, 0.0), *((t, 0.05) for t in times), (times[-1] + 0.05, 0.0)])


def test_bags_of_walks_past_a_pole_set_the_boxs_beam_and_keep_the_rest(tmp_path, write_bag,
                                                                       capsys):
    for name, beam_deg in (('a', 15.0), ('b', 18.0)):
        bag_of(write_bag, tmp_path / name, pass_a_pole(beam_deg))
    box = tmp_path / 'box.yaml'
    box.write_text('dropout: {low: 0.01, high: 0.01, why: "sonar_stats, 2 h"}\n')
    beam_width.main([str(tmp_path / 'a'), str(tmp_path / 'b'), '--offset', '0.3',
                     '--radius', '0.0125', '--box', str(box), '--plot',
                     str(tmp_path / 'pole.png'), '--cylinder'])
    assert (tmp_path / 'pole.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    out = capsys.readouterr().out
    assert 'approach 1:' in out and 'heard from 2.2' in out and 'approach 2:' in out
    measured = load_sonar_box(box)
    assert measured['beam_deg'][0] == pytest.approx(15.0, abs=0.5)
    assert measured['beam_deg'][2] == pytest.approx(18.0, abs=0.5)
    assert measured['dropout'][:1] == (0.01,)
    assert measured['cylinder_m'][0] == measured['cylinder_m'][2] == pytest.approx(2.29,
                                                                                   abs=0.01)
    assert 'left the beam at' in yaml.safe_load(box.read_text())['beam_deg']['why']


def test_an_offset_wider_than_the_last_reading_is_refused_naming_the_axis(tmp_path, write_bag):
    bag_of(write_bag, tmp_path / 'a', pass_a_pole(20.0))
    box = tmp_path / 'box.yaml'
    with pytest.raises(SystemExit, match="nearer than the offset 1.2 m: is it measured from"):
        beam_width.main([str(tmp_path / 'a'), '--offset', '1.2', '--radius', '0.01',
                         '--box', str(box)])
    assert not box.exists()


def test_a_walk_that_stops_with_the_pole_ahead_says_walk_on(tmp_path, write_bag):
    bag_of(write_bag, tmp_path / 'a', pass_a_pole(20.0)[:40])
    with pytest.raises(SystemExit, match='none of 1 approaches did the pole leave the beam: '
                                         'heard until the approach ended'):
        beam_width.main([str(tmp_path / 'a'), '--offset', '0.3', '--radius', '0.01'])


def test_a_negative_offset_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit):
        beam_width.main([str(tmp_path), '--offset', '-0.3', '--radius', '0.01'])
    assert 'need --offset > 0' in capsys.readouterr().err


def test_a_pole_heard_from_the_start_gives_no_cylinder_range_and_no_box(tmp_path, write_bag,
                                                                        capsys):
    bag_of(write_bag, tmp_path / 'a', pass_a_pole(20.0, start=2.0))
    box = tmp_path / 'box.yaml'
    with pytest.raises(SystemExit, match='start further from it than it echoes'):
        beam_width.main([str(tmp_path / 'a'), '--offset', '0.3', '--radius', '0.0125',
                         '--box', str(box), '--cylinder'])
    assert not box.exists()
    beam_width.main([str(tmp_path / 'a'), '--offset', '0.3', '--radius', '0.0125'])
    assert 'degrees (from the start)' in capsys.readouterr().out
