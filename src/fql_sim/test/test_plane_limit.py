import math

import numpy as np
import pytest
import yaml

from fql_sim import plane_limit
from fql_sim.echoes import EchoModel, load_sonar_box, shifted
from fql_sim.plane_limit import arcs, box_entry, limits, turn_time, whole

INF = np.inf


def turn_before_a_wall(limit_deg, wall_m=0.5, turns=2.5, ping_deg=1.2, start_deg=100.0,
                       ping_s=0.1, walls_deg=(0.0,)):
    """(times s, front readings m, headings rad) turning in place, the sonar at the
    turn's centre: each wall (its normal walls_deg off heading 0) heard at wall_m within
    limit_deg of its normal, and a farther one at 45 degrees off the first."""
    t, r, heading = [], [], []
    for k in range(int(360 * turns / ping_deg)):
        facing = start_deg + k * ping_deg
        off = [abs((facing - w + 180.0) % 360.0 - 180.0) for w in (*walls_deg, 45.0)]
        t.append(k * ping_s)
        heading.append(math.radians(facing))
        r.append(wall_m if min(off[:-1]) <= limit_deg else
                 2.0 if off[-1] <= limit_deg else INF)
    return np.array(t), np.array(r), np.array(heading)


@pytest.mark.parametrize('limit_deg', [12.0, 20.0, 27.5])
def test_the_limit_is_half_an_arc_of_a_full_turn(limit_deg):
    t, r, _ = turn_before_a_wall(limit_deg)
    found = whole(t, arcs(t, r))
    assert [arc[2] for arc in found] == [0.5, 0.5]  # the far wall's arcs are not its
    turn, _ = turn_time([(a + b) / 2 for a, b, _ in found])
    assert turn == pytest.approx(30.0, abs=0.1)  # 300 pings of 0.1 s
    measured = limits(t, found, turn)
    assert measured == pytest.approx([limit_deg] * 2, abs=0.6)  # within half a ping


def test_an_arc_the_turn_cut_is_left_out():
    t, r, _ = turn_before_a_wall(20.0, start_deg=-10.0, turns=2.5)
    assert len(arcs(t, r)) == 3 and len(whole(t, arcs(t, r))) == 2


@pytest.mark.parametrize('plane_deg, wall_m', [(18.0, 0.5), (20.0, 0.5), (30.0, 0.5),
                                               (18.0, 0.9)])
def test_the_cr6_as_built_turning_before_a_wall_measures_plane_deg(plane_deg, wall_m):
    # Its front sonar 10 cm ahead of the turn's centre, the HC-SR04's noise and loss;
    # at 0.9 m the limit has risen 3.5 degrees, and the box's plane_deg is taken back.
    from fql_sim.config import ROBOT_WORLD, make_world
    from fql_sim.shape_world import SHAPE_CELL_M, ShapeWorld, robot_as_built
    from fql_sim.shapes import shapes

    room = [(1.0, -5, 1.0, 5), (1.0, 5, -5, 5), (-5, 5, -5, -5), (-5, -5, 1.0, -5)]
    cfg = make_world(**ROBOT_WORLD, cell_m=SHAPE_CELL_M)
    model = shifted(EchoModel(), {'plane_deg': plane_deg})
    world = ShapeWorld(cfg, robot_as_built(), scene=shapes(room), starts=[(0.0, 0.0)], seed=1,
                       echo_model=model)
    world.reset(seed=1)
    world.place(np.array([0.9 - wall_m, 0.0, math.pi]))
    r = [world.move(0.0, math.radians(1.1))[0][1] for _ in range(800)]
    t = np.arange(800) * 0.1
    found = whole(t, arcs(t, r))
    measured = limits(t, found, turn_time([(a + b) / 2 for a, b, _ in found])[0])
    row = {'range_m': float(np.median([arc[2] for arc in found])), 'limits_deg': measured}
    assert row['range_m'] == pytest.approx(wall_m, abs=0.02)
    assert box_entry([row])['low'] == pytest.approx(plane_deg, abs=1.0)
    assert box_entry([row])['high'] == pytest.approx(plane_deg, abs=1.0)


def turn_bag(write_bag, path, limit_deg, odom=False, **kwargs):
    t, r, heading = turn_before_a_wall(limit_deg, **kwargs)
    t = t + 1.0
    still = [(s, 2.0) for s in t]
    write_bag(path, {'left': still, 'front': list(zip(t, r, strict=True)), 'right': still},
              [(0.5, 0.0), *((s, 0.0, 0.2) for s in t), (t[-1] + 0.05, 0.0)],
              list(zip(t[::5], np.angle(np.exp(1j * heading[::5])), strict=True)) if odom
              else ())


def test_bags_of_turns_set_the_boxs_plane_deg_and_keep_the_rest(tmp_path, write_bag, capsys):
    turn_bag(write_bag, tmp_path / 'a', 19.0)
    turn_bag(write_bag, tmp_path / 'b', 22.0)
    box = tmp_path / 'box.yaml'
    box.write_text('dropout: {low: 0.01, high: 0.01, why: "sonar_stats, 2 h"}\n')
    plane_limit.main([str(tmp_path / 'a'), str(tmp_path / 'b'), '--box', str(box),
                      '--plot', str(tmp_path / 'turns.png')])
    assert (tmp_path / 'turns.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert 'turn 1:' in capsys.readouterr().out
    measured = load_sonar_box(box)
    assert measured['plane_deg'][0] == pytest.approx(19.0, abs=0.6)
    assert measured['plane_deg'][2] == pytest.approx(22.0, abs=0.6)
    assert measured['dropout'][:1] == (0.01,)
    assert 'a wall at 0.50-0.50 m, 2 of 2 turns (4 arcs)' in \
        yaml.safe_load(box.read_text())['plane_deg']['why']


def test_a_turn_short_of_two_full_turns_says_turn_longer(tmp_path, write_bag):
    turn_bag(write_bag, tmp_path / 'a', 20.0, turns=1.0)
    box = tmp_path / 'box.yaml'
    with pytest.raises(SystemExit, match='none of 1 turns gave a whole arc of the wall: 1 '
                                         'whole arcs .* turn two full turns or more'):
        plane_limit.main([str(tmp_path / 'a'), '--box', str(box)])
    assert not box.exists()


def test_a_bag_of_walking_only_has_no_turn(tmp_path, write_bag):
    write_bag(tmp_path / 'a', {'front': [(0.0, 1.0), (0.1, 1.0)]}, [(0.0, 0.05)])
    with pytest.raises(SystemExit, match='no turning stretch'):
        plane_limit.main([str(tmp_path / 'a')])


def test_in_a_square_room_the_odometry_tells_one_walls_arcs_from_the_others(tmp_path,
                                                                            write_bag):
    # Four walls as near: their arcs come four times a turn. The odometry's heading pairs
    # the arcs a turn apart; with no odometry each arc is taken for a turn's.
    square = {'walls_deg': (0.0, 90.0, 180.0, 270.0), 'turns': 2.2}
    turn_bag(write_bag, tmp_path / 'odom', 20.0, odom=True, **square)
    turn_bag(write_bag, tmp_path / 'blind', 20.0, **square)
    (row,) = plane_limit.measure([tmp_path / 'odom'])
    assert (row['turn_s'], row['how']) == (pytest.approx(30.0, abs=0.1),
                                           'arcs a turn apart on /odom')
    assert row['limits_deg'] == pytest.approx([20.0] * 8, abs=0.6)
    (blind,) = plane_limit.measure([tmp_path / 'blind'])
    assert blind['how'] == 'no /odom: one wall assumed'
    assert blind['limits_deg'] == pytest.approx([80.0] * 8, abs=2.5)


def test_odometry_that_never_pairs_two_arcs_gives_the_turn_by_its_rate():
    # Odometry 20% slow: the arcs 360 degrees apart look 288 apart, so the rate decides.
    t = np.arange(0.0, 60.0, 0.5)
    turn, how = turn_time([10.0, 40.0], (t, 0.8 * 2 * math.pi * t / 30.0))
    assert (turn, how) == (pytest.approx(37.5), "/odom's turn rate")
    with pytest.raises(ValueError, match='did not turn'):
        turn_time([10.0, 40.0], (t, np.zeros_like(t)))


def test_a_folder_that_is_no_bag_and_nan_ranges_are_told_apart(tmp_path, write_bag):
    (tmp_path / 'junk').mkdir()
    (tmp_path / 'junk' / 'metadata.yaml').write_text('{not: a bag')
    with pytest.raises(SystemExit, match="cannot read '.*junk' as a rosbag2 bag"):
        plane_limit.main([str(tmp_path / 'junk')])
    # A NaN range (a driver's fault) is a reading lost, as inf is.
    t, r, _ = turn_before_a_wall(20.0)
    nan = np.where(np.isinf(r), np.nan, r)
    assert whole(t, arcs(t, nan)) == whole(t, arcs(t, r))
