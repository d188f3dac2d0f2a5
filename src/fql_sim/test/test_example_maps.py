from pathlib import Path

import numpy as np
import pytest

from fql_sim import example_maps
from fql_sim.config import make_world
from fql_sim.maps import load_map
from fql_sim.ros_map import load_ros_map, save_ros_map
from fql_sim.shape_world import SHAPE_CELL_M, ShapeWorld, robot_as_built, scene_from_grid

MAPS = Path(__file__).resolve().parents[1] / 'maps'


def test_a_saved_ros_map_loads_as_it_was_drawn(tmp_path):
    blocked = np.zeros((3, 4), bool)
    blocked[0, 1] = blocked[2, 3] = True
    save_ros_map(tmp_path / 'm.yaml', blocked, 0.05, (1.5, -2.0, 0.0))
    m = load_ros_map(tmp_path / 'm.yaml')
    assert m.blocked.tolist() == blocked.tolist()
    assert (m.resolution, m.origin) == (0.05, (1.5, -2.0, 0.0))
    assert (tmp_path / 'm.pgm').read_bytes()[:11] == b'P5\n4 3\n255\n'


@pytest.mark.parametrize('name', sorted(example_maps.MAPS))
def test_the_shipped_file_is_what_the_module_draws(name):
    # Fails when a map's drawing changed and its files were not written again
    # (python -m fql_sim.example_maps src/fql_sim/maps).
    m = load_ros_map(MAPS / f'{name}.yaml')
    assert m.resolution == example_maps.RESOLUTION_M
    assert (m.blocked == example_maps.MAPS[name]().blocked).all()


def test_the_office_has_room_to_start_in_each_of_its_four_rooms():
    config = make_world('hc_sr04', 'continuous', map_path=str(MAPS / 'office.yaml'),
                        cell_m=SHAPE_CELL_M)
    world = ShapeWorld(config, robot_as_built(), seed=3)
    rooms = set()
    for _ in range(200):
        world.reset()
        x, y, _ = world.pose()
        rooms.add((x > 4.0, y > 3.0))
    assert len(rooms) == 4


def test_the_slanted_halls_walls_trace_to_planes_at_their_angles():
    scene = scene_from_grid(load_map(MAPS / 'slanted_hall.yaml', SHAPE_CELL_M), SHAPE_CELL_M)
    x0, y0, x1, y1 = scene.segments.T
    long = np.hypot(x1 - x0, y1 - y0) > 2.0
    angles = np.degrees(np.arctan2(y1 - y0, x1 - x0))[long] % 180
    for deg in (20.0, 35.0):
        assert np.abs(angles - deg).min() < 2.0, angles
