import math

import numpy as np
import pytest

mujoco = pytest.importorskip('mujoco')

from fql_sim.echoes import CORNER, CYLINDER, EDGE, NONE, PLANE, EchoModel  # noqa: E402
from fql_sim.scene import SLAB_M, Scene, furnish  # noqa: E402
from fql_sim.shapes import shapes  # noqa: E402
from fql_sim.sonar3d import Sonar3d  # noqa: E402

SONAR = np.array([0.0, 0.0, 0.10])
AHEAD = np.array([1.0, 0.0, 0.0])


def sonar(scene, model=None):
    m = mujoco.MjModel.from_xml_string(
        f'<mujoco><compiler angle="radian"/><worldbody>\n{scene.xml()}\n</worldbody></mujoco>')
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    return Sonar3d(scene, m, d, model or EchoModel())


def bare(plan, boxes=(), low=()):
    return Scene(plan, np.full(len(plan.circles), 1.0), np.array(boxes, float).reshape(-1, 7),
                 np.array(low, float).reshape(-1, 7))


def test_a_wall_ahead_is_heard_at_its_distance_and_not_past_the_plane_limit():
    for deg in (10, 19, 21, 30):
        a = math.radians(deg)
        # A wall through (0.5, 0) whose normal is deg off the axis.
        along = np.array([-math.sin(a), math.cos(a)])
        ends = np.concatenate([(0.5, 0) - 2 * along, (0.5, 0) + 2 * along])
        r, kind = sonar(bare(shapes(segments=[ends]))).echo(SONAR, AHEAD)
        if deg < 20:
            assert (r, kind) == (pytest.approx(0.5 * math.cos(a)), PLANE)
        else:
            assert kind == NONE


def test_a_pitched_sonar_misses_the_wall_that_a_level_one_hears():
    s = sonar(bare(shapes(segments=[(0.5, -2, 0.5, 2)])))
    assert s.echo(SONAR, AHEAD) == (pytest.approx(0.5), PLANE)
    pitch = math.radians(25)
    assert s.echo(SONAR, np.array([math.cos(pitch), 0.0, math.sin(pitch)]))[1] == NONE


def test_a_table_top_above_the_beam_is_not_heard_and_the_wall_behind_it_is():
    # The legs 24 degrees and more off the axis, outside the beam.
    plan = shapes(segments=[(3.0, -2, 3.0, 2)], circles=[
        (0.8, -0.7, 0.02), (1.6, -0.7, 0.02), (0.8, 0.7, 0.02), (1.6, 0.7, 0.02)])
    table = furnish(plan, np.random.default_rng(0))
    assert table.boxes[0, 2] > 0.7
    assert sonar(table).echo(SONAR, AHEAD) == (pytest.approx(3.0), PLANE)
    # The same box with its face at the sonar's height is heard at that face.
    low = table.boxes.copy()
    low[0, 2] = 0.10
    assert sonar(Scene(plan, table.heights, low, table.low)).echo(SONAR, AHEAD) == \
        (pytest.approx(0.8 - 0.02), PLANE)


def test_a_seats_front_edge_is_heard_in_the_beam_only_within_edge_m():
    plan = shapes(segments=[(3.0, -2, 3.0, 2)])
    seat = (1.5, 0.0, 0.45, 0.5, 1.0, SLAB_M / 2, 0.0)
    up = np.array([1.0, 0.0, 0.45 - 0.10])  # aimed at the seat's front
    up /= np.linalg.norm(up)
    edge = math.hypot(1.0, 0.45 - SLAB_M / 2 - 0.10)
    assert sonar(bare(plan, [seat]), EchoModel(edge_m=1.1)).echo(SONAR, up) == \
        (pytest.approx(edge), EDGE)
    # Nearer than edge_m no more: the wall's plane, its normal 19 degrees off the axis.
    assert sonar(bare(plan, [seat]), EchoModel(edge_m=1.0)).echo(SONAR, up) == \
        (pytest.approx(3.0), PLANE)


def test_a_chair_leg_under_its_seat_is_heard():
    plan = shapes(circles=[(1.0, 0.0, 0.02), (1.45, 0.0, 0.02), (1.0, 0.6, 0.02),
                           (1.45, 0.6, 0.02)])
    chair = furnish(plan, np.random.default_rng(0))
    assert len(chair.boxes) == 1
    assert sonar(chair).echo(SONAR, AHEAD) == (pytest.approx(0.98), CYLINDER)


def test_a_chair_leg_is_heard_from_every_side_out_to_cylinder_m():
    for deg in range(0, 360, 45):
        a = math.radians(deg)
        at = SONAR[:2] + 1.0 * np.array([math.cos(a), math.sin(a)])
        s = sonar(bare(shapes(circles=[(*at, 0.02)])))
        assert s.echo(SONAR, np.array([math.cos(a), math.sin(a), 0.0])) == \
            (pytest.approx(0.98), CYLINDER)
    s = sonar(bare(shapes(circles=[(2.0, 0.0, 0.02)])), EchoModel(cylinder_m=1.9))
    assert s.echo(SONAR, AHEAD)[1] == NONE


def test_a_concave_corner_is_heard_far_and_a_convex_edge_only_near():
    # Walls meeting at (1, 0), seen at 45 degrees to both: no plane echo.
    corner = shapes(segments=[(1, 0, 2, 1), (1, 0, 2, -1)])  # opening away: convex to us
    room = shapes(segments=[(1, 0, 0, 1), (1, 0, 0, -1)])  # opening towards us: concave
    assert sonar(bare(room)).echo(SONAR, AHEAD) == (pytest.approx(1.0),
                                                     CORNER)
    assert sonar(bare(corner), EchoModel(edge_m=1.2)).echo(SONAR, AHEAD) == \
        (pytest.approx(1.0), EDGE)
    assert sonar(bare(corner), EchoModel(edge_m=0.9)).echo(SONAR, AHEAD)[1] == NONE


def test_a_low_threshold_strip_is_heard_only_as_its_edge_and_only_near():
    strip = (0.4, 0.0, 0.02, 0.025, 0.4, 0.02, 0.0)
    plan = shapes(segments=[(3.0, -2, 3.0, 2)])
    far = sonar(bare(plan, low=[strip]), EchoModel(edge_m=0.0))
    assert far.echo(SONAR, AHEAD) == (pytest.approx(3.0), PLANE)  # passes over it
    near = sonar(bare(plan, low=[strip]), EchoModel(edge_m=0.5))
    r, kind = near.echo(SONAR, AHEAD)
    assert kind == EDGE and r == pytest.approx(math.hypot(0.375, 0.06))


def test_a_soft_sofa_is_not_heard_and_hides_the_wall_behind_it():
    sofa = [(1.0, -0.5), (1.4, -0.5), (1.4, 0.5), (1.0, 0.5)]
    wall = (2.0, -2.0, 2.0, 2.0)
    assert sonar(bare(shapes(segments=[wall], polygons=[sofa]))).echo(SONAR, AHEAD) == \
        (pytest.approx(1.0), PLANE)
    assert sonar(bare(shapes(segments=[wall], soft_polygons=[sofa]))).echo(SONAR, AHEAD) == \
        (math.inf, NONE)
