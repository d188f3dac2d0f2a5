import math

import numpy as np
import pytest

from fql_sim.shapes import CIRCLE, FACE, NOTHING, VERTEX, cast, shapes


def one(scene, x, y, angle_deg, max_m=np.inf):
    t, n, kind, index = cast(scene, x, y, math.radians(angle_deg), max_m)
    return t[0], n[0], kind[0], index[0]


def test_a_ray_meets_a_wall_at_its_distance_with_its_true_normal():
    wall = shapes(segments=[(2.0, -1.0, 2.0, 1.0)])  # x = 2
    t, n, kind, index = one(wall, 0.0, 0.0, 0.0)
    assert (t, kind, index) == (2.0, FACE, 0) and n.tolist() == [-1.0, 0.0]
    t, n, kind, _ = one(wall, 0.0, 0.0, 20.0)  # 20 degrees off the normal
    assert t == pytest.approx(2.0 / math.cos(math.radians(20.0)), abs=1e-12)
    assert kind == FACE and np.allclose(n, [-1.0, 0.0])


def test_a_slanted_wall_is_one_plane_whatever_the_ray():
    # A wall at 30 degrees through (1, 0): its normal is the same for every ray.
    a = math.radians(30.0)
    wall = shapes(segments=[(1.0 - 3 * math.cos(a), -3 * math.sin(a),
                             1.0 + 3 * math.cos(a), 3 * math.sin(a))])
    t, n, kind, _ = cast(wall, 0.0, 0.0, np.radians([-20.0, 0.0, 20.0]))
    assert (kind == FACE).all()
    assert np.allclose(n, [-math.sin(a), math.cos(a)], atol=1e-15)  # one, facing the robot
    assert t[1] == pytest.approx(1.0, abs=1e-12)


def test_the_normal_faces_the_ray_from_either_side():
    wall = shapes(segments=[(0.0, 1.0, 4.0, 1.0)])
    assert one(wall, 2.0, 0.0, 90.0)[1].tolist() == [0.0, -1.0]
    n = one(wall, 2.0, 2.0, -90.0)[1]
    assert np.allclose(n, [0.0, 1.0])


def test_a_circle_is_met_at_its_surface_with_a_radial_normal():
    leg = shapes(circles=[(3.0, 0.0, 0.5)])
    t, n, kind, index = one(leg, 0.0, 0.0, 0.0)
    assert (t, kind, index) == (2.5, CIRCLE, 0) and n.tolist() == [-1.0, 0.0]
    # Grazing: tangent at (3, 0.5), its normal perpendicular to the ray.
    t, n, kind, _ = one(leg, 0.0, 0.5, 0.0)
    assert kind == CIRCLE and t == pytest.approx(3.0) and np.allclose(n, [0.0, 1.0])
    assert one(leg, 0.0, 0.51, 0.0)[2] == NOTHING
    assert one(leg, 3.1, 0.0, 45.0)[0] == 0.0  # from inside: contact


def test_a_polygon_is_its_closed_edges():
    box = shapes(polygons=[[(1.0, -1.0), (3.0, -1.0), (3.0, 1.0), (1.0, 1.0)]])
    assert box.segments.shape == (4, 4)
    t, n, kind, index = one(box, 0.0, 0.0, 0.0)
    assert (t, kind) == (1.0, FACE) and n.tolist() == [-1.0, 0.0]
    assert box.segments[index].tolist() == [1.0, 1.0, 1.0, -1.0]


def test_a_ray_through_a_vertex_hits_the_vertex():
    box = shapes(polygons=[[(1.0, -1.0), (3.0, -1.0), (3.0, 1.0), (1.0, 1.0)]])
    t, n, kind, index = one(box, 0.0, -2.0, 45.0)  # through the corner (1, -1)
    assert kind == VERTEX and t == pytest.approx(math.sqrt(2.0), abs=1e-12)
    assert index == 0  # both edges meet there: the lowest index


def test_a_ray_along_a_segment_hits_its_nearer_end_face_on():
    wall = shapes(segments=[(2.0, 0.0, 5.0, 0.0)])
    t, n, kind, index = one(wall, 0.0, 0.0, 0.0)
    assert (t, kind, index) == (2.0, VERTEX, 0) and n.tolist() == [-1.0, -0.0]
    assert one(wall, 6.0, 0.0, 0.0)[2] == NOTHING  # it lies behind


def test_the_nearest_shape_wins_and_max_range_is_nothing():
    scene = shapes(segments=[(4.0, -1.0, 4.0, 1.0)], circles=[(2.0, 0.0, 0.25)])
    t, _, kind, index = one(scene, 0.0, 0.0, 0.0)
    assert (t, kind, index) == (1.75, CIRCLE, 0)
    t, n, kind, index = one(scene, 0.0, 0.0, 0.0, max_m=1.0)
    assert (t, kind, index) == (math.inf, NOTHING, -1) and n.tolist() == [0.0, 0.0]


def test_bad_shapes_are_refused():
    with pytest.raises(ValueError, match='segment 0 has no length'):
        shapes(segments=[(1.0, 1.0, 1.0, 1.0)])
    with pytest.raises(ValueError, match='circle 0 has no radius'):
        shapes(circles=[(1.0, 1.0, 0.0)])
    with pytest.raises(ValueError, match='a polygon needs 3 corners'):
        shapes(polygons=[[(0.0, 0.0), (1.0, 0.0)]])
    with pytest.raises(ValueError, match='segments must be finite'):
        shapes(segments=[(0.0, 0.0, math.nan, 1.0)])


def test_each_segment_end_is_one_vertex_in_the_order_segments_first_end_there():
    # -0.0 and 0.0 are one point; the first end seen is kept as the vertex.
    scene = shapes(segments=[(0.0, 0.0, 1.0, 0.0), (1.0, 0.0, 1.0, 2.0), (-0.0, 0.0, 0.0, 1.0)])
    points, ways = scene.vertices
    assert points.tolist() == [[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [0.0, 1.0]]
    assert [w.tolist() for w in ways] == [[[1.0, 0.0], [0.0, 1.0]], [[-1.0, 0.0], [0.0, 1.0]],
                                          [[0.0, -1.0]], [[0.0, -1.0]]]


def test_a_vertex_is_soft_where_a_soft_segment_ends():
    scene = shapes(segments=[(0.0, 0.0, 1.0, 0.0)],
                   soft_polygons=[[(1.0, 0.0), (2.0, 0.0), (2.0, 1.0)]])
    assert scene.vertices[0].tolist() == [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0]]
    assert scene.soft_vertices.tolist() == [False, True, True, True]


def test_a_scene_of_circles_has_no_vertices():
    scene = shapes(circles=[(1.0, 1.0, 0.1)])
    assert scene.vertices[0].shape == (0, 2) and scene.vertices[1] == []
    assert scene.soft_vertices.tolist() == []
