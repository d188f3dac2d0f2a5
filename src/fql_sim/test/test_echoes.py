import dataclasses
import math

import numpy as np
import pytest

from fql_sim.echoes import CORNER, CYLINDER, EDGE, NONE, PLANE, EchoModel, echo
from fql_sim.shapes import shapes

MODEL = EchoModel()


def panel(distance, half_length=1.5):
    """A large flat panel across the +x axis at this distance."""
    return shapes(segments=[(distance, -half_length, distance, half_length)])


def widest_heard_deg(scene, x=0.0, y=0.0, step=0.25):
    """The largest rotation of the sensor off the panel's normal at which it still hears
    the panel: the sweep of Dyrkacz's beam tests."""
    heard = [a for a in np.arange(0.0, 45.0, step)
             if echo(scene, MODEL, x, y, math.radians(a))[1] == PLANE]
    return max(heard)


@pytest.mark.parametrize(('distance', 'published_deg'), [(0.6, 20.0), (1.0, 23.5),
                                                         (1.5, 23.5)])
def test_a_flat_panel_swept_is_heard_out_to_the_published_half_angle(distance, published_deg):
    assert abs(widest_heard_deg(panel(distance)) - published_deg) <= 3.0
    assert echo(panel(distance), MODEL, 0.0, 0.0, 0.0) == (pytest.approx(distance), PLANE)


def test_a_thin_target_on_axis_is_lost_between_2_0_and_2_6_m():
    ranges = np.arange(1.5, 3.0, 0.05)
    heard = [r for r in ranges
             if echo(shapes(circles=[(r + 0.0125, 0.0, 0.0125)]), MODEL, 0, 0, 0)[1] == CYLINDER]
    lost = min(r for r in ranges if r not in heard)
    assert 2.0 <= lost <= 2.6 and all(r < lost for r in heard)


@pytest.mark.parametrize('wall_deg', [10, 30, 45, 60])
def test_a_wall_at_any_angle_is_silent_past_the_plane_limit_and_heard_inside_it(wall_deg):
    # A long wall through (1, 0) at wall_deg to the y axis: its normal is wall_deg off +x.
    a = math.radians(wall_deg)
    along = np.array([-math.sin(a), math.cos(a)])
    mid = np.array([1.0, 0.0])
    wall = shapes(segments=[(*(mid - 5 * along), *(mid + 5 * along))])
    r = math.cos(a)  # its length
    limit = MODEL.plane_limit_deg(r)
    for heading_deg in range(0, 360, 5):
        off = abs((heading_deg - wall_deg + 180) % 360 - 180)  # axis to the normal
        range_m, kind = echo(wall, MODEL, 0.0, 0.0, math.radians(heading_deg))
        if off <= limit - 0.5:
            assert (range_m, kind) == (pytest.approx(r), PLANE), heading_deg
        elif off >= limit + 0.5:
            assert kind == NONE, (heading_deg, kind)


def test_a_cylinder_is_heard_from_every_side():
    leg = shapes(circles=[(0.0, 0.0, 0.02)])
    for bearing in np.radians(np.arange(0, 360, 30)):
        x, y = math.cos(bearing), math.sin(bearing)
        assert echo(leg, MODEL, x, y, bearing + math.pi) == (pytest.approx(0.98), CYLINDER)


def test_a_concave_corner_is_heard_where_a_convex_edge_is_not():
    # Two walls meeting at (1.5, 0) at 45 degrees to the sensor's axis: both are past the
    # plane limit, so only their corner can echo.
    corner = [(1.5 - 1.0, 1.0), (1.5, 0.0), (1.5 - 1.0, -1.0)]
    room = shapes(segments=[(*corner[0], *corner[1]), (*corner[1], *corner[2])])
    assert echo(room, MODEL, 0.0, 0.0, 0.0) == (pytest.approx(1.5), CORNER)
    box = shapes(polygons=[[(1.5, 0.0), (2.5, 1.0), (3.5, 0.0), (2.5, -1.0)]])  # tip at 1.5 m
    assert echo(box, MODEL, 0.0, 0.0, 0.0) == (math.inf, NONE)
    assert echo(box, MODEL, 1.1, 0.0, 0.0) == (pytest.approx(0.4), EDGE)  # near: it diffracts


def test_a_target_behind_another_is_not_heard():
    # A wall slanted past the plane limit, its ends too far to diffract: silent, but in
    # the way of the leg behind it.
    leg = (2.0, 0.0, 0.05)
    assert echo(shapes(circles=[leg]), MODEL, 0.0, 0.0, 0.0) == (pytest.approx(1.95), CYLINDER)
    hidden = shapes(segments=[(1.0, -0.6, 2.0, 0.6)], circles=[leg])
    assert echo(hidden, MODEL, 0.0, 0.0, 0.0) == (math.inf, NONE)


def test_the_plane_limit_rises_from_its_near_value_and_levels():
    assert [MODEL.plane_limit_deg(r) for r in (0.3, 0.6, 0.8, 1.25, 2.0)] == [
        20.0, 20.0, pytest.approx(23.0), 23.5, 23.5]


def test_the_box_spans_what_the_issue_asks_and_its_corners_are_each_end():
    from fql_sim.echoes import SONAR_BOX, box_corners

    spans = {name: (low, high) for name, (low, _, high, _) in SONAR_BOX.items()}
    assert spans['plane_deg'][0] <= 18.0 and spans['plane_deg'][1] >= 30.0
    assert spans['edge_m'] == (0.0, 1.0) and spans['dropout'] == (0.0, 0.10)
    assert spans['beam_deg'][0] <= 10.0 and spans['beam_deg'][1] >= 25.0
    assert spans['contact_loss'] == (0.0, 1.0)
    assert all(low <= nominal <= high for low, nominal, high, _ in SONAR_BOX.values())
    corners = box_corners()
    assert len(corners) == 2 ** len(SONAR_BOX) == len({tuple(sorted(c.items())) for c in corners})
    assert all(c[n] in spans[n] for c in corners for n in c)


def test_a_soft_shape_sends_no_echo_and_hides_what_is_behind_it():
    wall = (2.0, -2.0, 2.0, 2.0)
    sofa = [(1.0, -0.5), (1.4, -0.5), (1.4, 0.5), (1.0, 0.5)]
    hard = shapes(segments=[wall], polygons=[sofa])
    soft = shapes(segments=[wall], soft_polygons=[sofa])
    assert echo(hard, EchoModel(), 0.0, 0.0, 0.0) == (pytest.approx(1.0), PLANE)
    assert echo(soft, EchoModel(), 0.0, 0.0, 0.0) == (math.inf, NONE)  # hidden wall
    beside = echo(soft, EchoModel(), 0.0, 1.5, 0.0)  # past the sofa: the wall again
    assert beside == (pytest.approx(2.0), PLANE)
    # Its corners neither: seen into at 45 degrees, a hard box's near corner is an edge.
    model = EchoModel(edge_m=2.0)
    at = (1.0 - 0.5, -0.5 - 0.5)
    assert echo(hard, model, *at, math.pi / 4)[1] == EDGE
    assert echo(soft, model, *at, math.pi / 4)[1] == NONE
    cushion = shapes(circles=[(1.0, 0.0, 0.1)])
    felt = dataclasses.replace(cushion, soft_circles=[True])
    assert echo(cushion, EchoModel(), 0.0, 0.0, 0.0)[1] == CYLINDER
    assert echo(felt, EchoModel(), 0.0, 0.0, 0.0) == (math.inf, NONE)


def test_a_soft_flag_for_each_shape_or_none():
    from fql_sim.shapes import Shapes

    with pytest.raises(ValueError, match='soft_segments must say for each of the 1 segments'):
        Shapes(np.array([(0, 0, 1, 0)]), np.zeros((0, 3)), soft_segments=[True, False])


def write_box(tmp_path, text):
    path = tmp_path / 'box.yaml'
    path.write_text(text)
    return path


def test_a_box_file_narrows_the_numbers_it_names_and_keeps_the_rest(tmp_path):
    from fql_sim.echoes import SONAR_BOX, box_corners, load_sonar_box

    box = load_sonar_box(write_box(tmp_path, 'edge_m: {low: 0.2, high: 0.4, why: "measured, '
                                   '3 boxes"}\ndropout: {low: 0.01, high: 0.01, why: one ping '
                                   'in 100}\n'))
    assert box['edge_m'] == (0.2, None, 0.4, 'measured, 3 boxes')
    assert box['dropout'][::2] == (0.01, 0.01)
    assert {k: v for k, v in box.items() if k not in ('edge_m', 'dropout')} == \
        {k: v for k, v in SONAR_BOX.items() if k not in ('edge_m', 'dropout')}
    corners = box_corners(box)
    # dropout measured to one value doubles no corner: 2 ** 5
    assert len(corners) == 32 == len({tuple(sorted(c.items())) for c in corners})
    assert {c['dropout'] for c in corners} == {0.01}
    assert {c['edge_m'] for c in corners} == {0.2, 0.4}


@pytest.mark.parametrize('text, match', [
    ('edge_m: [0, 1]\n', 'needs low, high and why'),
    ('edge_m: {low: 0.2, high: 0.4}\n', 'needs low, high and why'),
    ('edge: {low: 0.2, high: 0.4, why: x}\n', "'edge' is not a number of the box"),
    ('edge_m: {low: 0.5, high: 0.4, why: x}\n', 'low <= high'),
    ('dropout: {low: 0.0, high: 1.5, why: x}\n', r'high <= 1\.0'),
    ('edge_m: {low: .nan, high: 0.4, why: x}\n', 'low <= high'),
    ('edge_m: {low: true, high: 0.4, why: x}\n', 'low <= high'),
    ('edge_m: {low: 0.2, high: 0.4, why: ""}\n', 'why is the source'),
    ('[1, 2]\n', 'need a mapping'),
    ('', 'need a mapping'),
    ('edge_m: {low: 0.2\n', 'is not YAML'),
])
def test_a_bad_box_file_is_refused_naming_the_file_and_the_fault(tmp_path, text, match):
    from fql_sim.echoes import load_sonar_box

    path = write_box(tmp_path, text)
    with pytest.raises(ValueError, match=match) as err:
        load_sonar_box(path)
    assert str(path) in str(err.value)


def test_a_missing_box_file_is_refused_by_name(tmp_path):
    from fql_sim.echoes import load_sonar_box

    with pytest.raises(ValueError, match=f'cannot read sonar box {tmp_path}/none.yaml'):
        load_sonar_box(tmp_path / 'none.yaml')


def test_a_nominal_outside_the_box_is_refused_naming_it():
    from fql_sim.echoes import SONAR_BOX, EchoModel, check_inside

    box = {**SONAR_BOX, 'edge_m': (0.1, None, 0.3, 'measured')}
    check_inside(box, EchoModel(edge_m=0.2), 0.02, 0.5)
    with pytest.raises(ValueError, match=r'nominal edge_m 0.5 lies outside .*\[0.1, 0.3\]'):
        check_inside(box, EchoModel(), 0.02, 0.5)
    with pytest.raises(ValueError, match='nominal dropout 0.2'):
        check_inside(SONAR_BOX, EchoModel(), 0.2, 0.5)
