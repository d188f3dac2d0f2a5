"""The compiled shape world against the numpy one it compiles (fql_sim.shapes,
fql_sim.echoes, fql_sim.body): one answer for every ray, echo and pose."""

import dataclasses
import math

import numba
import numpy as np
import pytest

from fql_sim import body, echoes
from fql_sim.config import make_world
from fql_sim.echoes import SONAR_BOX, EchoModel, shifted
from fql_sim.maps import make_map
from fql_sim.scene import clearance
from fql_sim.shape_kernels import (
    _bounds,
    _circle_hit,
    _in_sight,
    _segment_hit,
    echo,
    echo_row,
    pack,
    room,
    touches,
)
from fql_sim.shape_world import robot_as_built, scene_from_grid, shape_worlds
from fql_sim.shapes import cast, shapes


@numba.njit
def nearest(pk, m, px, py, dx, dy):
    """The distance along the unit ray (px, py) + t (dx, dy) to map m's first shape (inf
    if none), from the kernels' own hit tests: what _in_sight screens."""
    seg, circ = pk.seg, pk.circ
    bounds = _bounds(pk.index, m)
    best = math.inf
    for k in range(bounds[0], bounds[1]):
        best = min(best, *_segment_hit(seg[k, 0], seg[k, 1], seg[k, 2], seg[k, 3], px, py,
                                       dx, dy))
    for k in range(bounds[2], bounds[3]):
        best = min(best, _circle_hit(circ[k, 0], circ[k, 1], circ[k, 2], px, py, dx, dy))
    return best


def in_sight(pk, m, px, py, tx, ty, r):
    return _in_sight(pk.seg, pk.circ, _bounds(pk.index, m), px, py, tx, ty, r)


def scratch_for(footprint):
    return (np.empty_like(footprint.body), np.empty_like(footprint.legs),
            np.empty((len(footprint.body), 4)))


@pytest.fixture(scope='module')
def robot():
    return robot_as_built()


@pytest.mark.parametrize('family', ['blobs', 'pillars', 'furniture', 'slanted'])
def test_kernels_agree_with_the_numpy_model_on_a_family_map(family, robot):
    config = make_world('hc_sr04', 'continuous', map_family=family, soft_sofa=True)
    room = make_map(config, np.random.default_rng(5))
    scene = scene_from_grid(room.grid, config.cell_m, room.soft)
    assert scene.soft_segments.any() == (family == 'furniture')  # its sofa
    other = shapes(circles=[(1.0, 1.0, 0.3)])
    packed = pack([other, scene])  # map 1: its arrays start past map 0's
    model = EchoModel(edge_m=0.8)
    fp = robot.footprint
    rng = np.random.default_rng(0)
    heard = contacts = 0
    for _ in range(400):
        x, y, h = rng.uniform(0, 4), rng.uniform(0, 4), rng.uniform(-math.pi, math.pi)
        assert echo(packed, 1, x, y, h, echo_row(model)) == pytest.approx(
            echoes.echo(scene, model, x, y, h)[0], abs=1e-9)
        assert nearest(packed, 1, x, y, math.cos(h), math.sin(h)) == pytest.approx(
            cast(scene, x, y, h)[0][0], abs=1e-9)
        touching = body.touches(fp, scene, x, y, h)
        assert touches(packed, 1, x, y, h, fp.body, fp.legs, fp.leg_radius, fp.reach_m,
                       scratch_for(fp)) == touching
        heard += math.isfinite(echoes.echo(scene, model, x, y, h)[0])
        contacts += touching
    assert 0 < heard < 400 and 0 < contacts < 400  # both answers were asked of each


CORNERS = [{'beam_deg': 2.0, 'plane_deg': 2.0, 'plane_max_deg': 2.0, 'edge_m': 4.0},
           {'beam_deg': 10.0, 'plane_deg': 18.0, 'edge_m': 0.0, 'cylinder_m': 1.6},
           {'beam_deg': 25.0, 'plane_deg': 30.0, 'plane_max_deg': 33.5, 'edge_m': 1.0},
           {'beam_deg': 90.0, 'plane_deg': 90.0, 'plane_max_deg': 90.0, 'edge_m': 4.0}]


@pytest.mark.parametrize('corner', CORNERS)
def test_the_kernels_screens_skip_no_echo_at_the_models_extremes(corner):
    """The compiled echo screens targets (a plane's normal, a point's cone) before its
    exact tests: at every extreme of the model, it still hears what numpy hears."""
    config = make_world('hc_sr04', 'continuous', map_family='indoor')
    scene = scene_from_grid(make_map(config, np.random.default_rng(11)).grid, config.cell_m)
    packed, model = pack([scene]), dataclasses.replace(EchoModel(), **corner)
    rng = np.random.default_rng(2)
    heard = 0
    for _ in range(300):
        x, y, h = rng.uniform(0, 6), rng.uniform(0, 6), rng.uniform(-math.pi, math.pi)
        expected = echoes.echo(scene, model, x, y, h)[0]
        assert echo(packed, 0, x, y, h, echo_row(model)) == pytest.approx(expected, abs=1e-9)
        heard += math.isfinite(expected)
    assert 0 < heard < 300


def test_a_target_is_in_sight_where_the_ray_to_it_stops_at_it():
    """The sight test against nearest's answer, for points on walls, at their corners and in
    the open (where only a shape beyond the point, outside the sight line's box, says
    that the ray meets anything at all)."""
    scene = shapes(segments=[(0.0, 0.0, 3.0, 0.0), (3.0, 0.0, 3.0, 3.0), (1.0, 1.0, 2.0, 2.0)],
                   circles=[(1.0, 2.5, 0.2)])
    packed = pack([scene])
    rng = np.random.default_rng(4)
    targets = np.vstack([rng.uniform(-0.5, 3.5, (300, 2)), scene.vertices[0],
                         [(1.5, 0.0), (3.0, 1.5), (1.5, 1.5), (1.0, 2.3)]])
    seen = []
    for _ in range(4):
        px, py = rng.uniform(0.2, 2.8, 2)
        for tx, ty in targets:
            r = math.hypot(tx - px, ty - py)
            t = nearest(packed, 0, px, py, (tx - px) / r, (ty - py) / r)
            expected = math.isfinite(t) and t >= r - 1e-6
            assert in_sight(packed, 0, px, py, tx, ty, r) == expected
            seen.append(expected)
    assert 0 < sum(seen) < len(seen)
    assert not in_sight(packed, 0, 0.5, 0.5, 0.5, -1.0, 1.5)  # the wall hides it
    assert in_sight(packed, 0, 1.5, 0.5, 2.5, 0.5, 1.0)  # open air, the wall beyond
    assert not in_sight(pack([shapes(segments=[(0.0, 0.0, 1.0, 0.0)])]), 0,
                         0.5, 0.5, 0.5, 1.0, 0.5)  # open air, nothing beyond


def test_room_is_the_distance_to_the_nearest_wall_or_leg():
    scene = shapes(segments=[(0.0, 0.0, 2.0, 0.0)], circles=[(1.0, 1.0, 0.1)])
    packed = pack([shapes(circles=[(5.0, 5.0, 1.0)]), scene])
    assert room(packed, 1, 1.0, 0.3) == pytest.approx(0.3, abs=1e-12)  # the wall's middle
    assert room(packed, 1, 1.0, 0.7) == pytest.approx(0.2, abs=1e-12)  # the leg's side
    assert room(packed, 1, 3.0, -1.0) == pytest.approx(math.sqrt(2.0), abs=1e-12)  # its end
    assert room(pack([shapes()]), 0, 0.0, 0.0) == math.inf
    points = np.random.default_rng(3).uniform(-1.0, 3.0, (50, 2))
    assert [room(packed, 1, x, y) for x, y in points] == pytest.approx(
        clearance(scene, points).tolist(), abs=1e-12)  # its numpy twin


def test_a_ray_along_a_wall_and_through_a_vertex_stop_where_numpy_says():
    scene = shapes(segments=[(1.0, 0.0, 2.0, 0.0), (2.0, 0.0, 2.0, 1.0)])
    packed = pack([scene])
    assert nearest(packed, 0, 0.0, 0.0, 1.0, 0.0) == cast(scene, 0.0, 0.0, 0.0)[0][0] == 1.0
    d = 1 / math.sqrt(2)
    assert nearest(packed, 0, 1.0, -1.0, d, d) == pytest.approx(math.sqrt(2))


def test_a_plane_limit_drawn_from_the_box_shifts_the_curve_and_keeps_its_shape():
    model = EchoModel()
    high = shifted(model, {'plane_deg': 30.0})
    assert high.plane_limit_deg(0.5) == 30.0
    assert high.plane_limit_deg(3.0) == pytest.approx(33.5)  # levels 13.5 above, as 23.5
    assert shifted(model, {'plane_deg': 18.0}).plane_limit_deg(3.0) == pytest.approx(21.5)


def test_episodes_draw_their_sonar_within_the_box_and_a_corner_holds(robot):
    config = make_world('hc_sr04', 'continuous', map_family='rooms', steps_per_episode=3)
    world = shape_worlds(config, list(range(8)), robot, box=SONAR_BOX)
    world.reset()
    drawn = []
    for _ in range(7):  # two episodes each
        drawn.append(world.params.copy())
        world.step(np.ones(8, dtype=int))
    values = np.concatenate(drawn)
    for name, column in (('plane_deg', 0), ('beam_deg', 4), ('edge_m', 5), ('cylinder_m', 6)):
        low, _, high, _ = SONAR_BOX[name]
        assert low <= values[:, column].min() < values[:, column].max() <= high
    assert len(np.unique(values[:, 0])) >= 16  # each world, each episode its own
    corner = {name: SONAR_BOX[name][2] for name in SONAR_BOX}
    world.at_corner(corner)
    for _ in range(4):
        world.step(np.ones(8, dtype=int))
        assert (world.params[:, 4] == 25.0).all() and (world.dropout == 0.1).all()
