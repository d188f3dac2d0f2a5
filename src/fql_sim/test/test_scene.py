import math

import numpy as np
import pytest

from fql_sim.scene import (
    CHAIR_SIDE_M,
    LOW_CLEAR_M,
    SEAT_M,
    SLAB_M,
    TABLE_TOP_M,
    WALL_HEIGHT_M,
    clearance,
    furnish,
    furniture,
)
from fql_sim.shapes import shapes


def legs_at(x0, y0, x1, y1, r=0.02):
    return [(x0, y0, r), (x1, y0, r), (x0, y1, r), (x1, y1, r)]


def test_four_legs_at_a_rectangles_corners_are_one_piece_and_a_lone_one_is_not():
    circles = np.array(legs_at(1.0, 1.0, 1.45, 1.45) + [(3.0, 3.0, 0.05)] +
                       legs_at(2.0, 0.5, 3.2, 1.4))
    pieces = furniture(circles)
    assert [sorted(legs.tolist()) for legs, _ in pieces] == [[0, 1, 2, 3], [5, 6, 7, 8]]
    assert pieces[0][1] == (1.0, 1.0, 1.45, 1.45)
    assert pieces[1][1] == (2.0, 0.5, 3.2, 1.4)


def test_a_chair_gets_a_seat_a_table_a_top_and_their_legs_end_under_them():
    plan = shapes(circles=legs_at(1.0, 1.0, 1.45, 1.45) + legs_at(2.0, 0.5, 3.2, 1.4) +
                  [(4.0, 4.0, 0.05)])
    scene = furnish(plan, np.random.default_rng(1))
    seat, top = scene.boxes
    assert 1.45 - 1.0 <= CHAIR_SIDE_M < 3.2 - 2.0
    assert SEAT_M[0] <= seat[2] + SLAB_M / 2 <= SEAT_M[1]
    assert TABLE_TOP_M[0] <= top[2] + SLAB_M / 2 <= TABLE_TOP_M[1]
    assert seat[:2].tolist() == pytest.approx([1.225, 1.225])
    assert seat[3:6].tolist() == pytest.approx([0.225 + 0.02, 0.225 + 0.02, SLAB_M / 2])
    assert scene.heights[:4] == pytest.approx([seat[2] - SLAB_M / 2] * 4)
    assert scene.heights[4:8] == pytest.approx([top[2] - SLAB_M / 2] * 4)
    assert scene.heights[8] == WALL_HEIGHT_M  # a post


def test_low_obstacles_lie_clear_of_every_shape_and_of_the_robot():
    room = shapes(polygons=[[(0, 0), (4, 0), (4, 4), (0, 4)]], circles=[(2.0, 2.0, 0.3)])
    free = np.random.default_rng(0).uniform(0.2, 3.8, (500, 2))
    scene = furnish(room, np.random.default_rng(2), free, low=8,
                    clear_of=((1.0, 1.0), 0.35))
    assert len(scene.low) == 8
    for cx, cy, cz, hl, hw, hz, yaw in scene.low:
        along = np.linspace(-hl, hl, 9)[:, None] * (math.cos(yaw), math.sin(yaw))
        points = np.array([cx, cy]) + along
        assert clearance(room, points).min() >= LOW_CLEAR_M + hw - 1e-9
        assert np.hypot(*(points - (1.0, 1.0)).T).min() >= 0.35 + hw - 1e-9
        assert cz == hz  # on the floor
    heights = sorted({round(2 * hz, 3) for *_, hz, _ in scene.low})
    assert heights == [0.012, 0.04]  # cables and thresholds


def test_no_free_point_no_low_obstacle():
    assert len(furnish(shapes(circles=[(1, 1, 0.1)]), np.random.default_rng(0), low=3).low) == 0


def test_clearance_is_the_distance_to_the_nearest_shape():
    room = shapes(segments=[(0, 0, 2, 0)], circles=[(5, 0, 1)])
    assert clearance(room, [(1, 0.5), (3, 3), (5, 3)]).tolist() == \
        pytest.approx([0.5, math.hypot(2, 3) - 1, 2.0])


def test_the_scene_is_mjcf_with_each_shape_in_its_group():
    plan = shapes(segments=[(0, 0, 1, 0)], circles=legs_at(1.0, 1.0, 1.45, 1.45))
    scene = furnish(plan, np.random.default_rng(1), [(3.0, 3.0)], low=1)
    text = scene.xml()
    assert text.count('type="box"') == 1 + 1 + 1  # a wall, a seat, a threshold
    assert text.count('type="cylinder"') == 4
    assert text.count('group="3"') == 1
