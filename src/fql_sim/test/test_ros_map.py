import math

import numpy as np
import pytest

from fql_sim.ros_map import load_ros_map, read_image
from fql_sim.trace import wall_segments


def write_map(folder, pixels, binary=True, **meta):
    """A map_server pair: map.pgm (P5 or P2) of pixels (top row first) and map.yaml."""
    h, w = pixels.shape
    if binary:
        (folder / 'map.pgm').write_bytes(b'P5\n# CREATOR: test\n%d %d\n255\n' % (w, h)
                                         + pixels.astype(np.uint8).tobytes())
    else:
        rows = '\n'.join(' '.join(str(v) for v in row) for row in pixels)
        (folder / 'map.pgm').write_text(f'P2\n{w} {h}\n255\n{rows}\n')
    fields = {'image': 'map.pgm', 'resolution': 0.05, 'origin': [-1.0, -2.0, 0.0],
              'negate': 0, 'occupied_thresh': 0.65, 'free_thresh': 0.196, **meta}
    (folder / 'map.yaml').write_text(''.join(f'{k}: {v}\n' for k, v in fields.items()))
    return folder / 'map.yaml'


def test_a_map_server_map_loads_with_its_thresholds_and_the_image_flipped(tmp_path):
    # White free, black occupied, grey unknown; the image's top row is the map's top.
    pixels = np.array([[0, 254, 205], [254, 254, 254]])
    for binary in (True, False):
        m = load_ros_map(write_map(tmp_path, pixels, binary))
        assert m.resolution == 0.05 and m.origin == (-1.0, -2.0, 0.0)
        assert m.blocked.tolist() == [[False, False, False], [True, False, True]]


def test_negate_reads_white_as_occupied(tmp_path):
    m = load_ros_map(write_map(tmp_path, np.array([[0, 255]]), negate=1))
    assert m.blocked.tolist() == [[False, True]]


@pytest.mark.parametrize(('meta', 'message'), [
    ({'resolution': 0}, 'resolution must be > 0'),
    ({'origin': '[1, 2]'}, 'origin must be [x, y, yaw]'),
    ({'mode': 'fancy'}, 'mode must be one of trinary, scale, raw'),
    ({'free_thresh': 0.9}, 'need 0 <= free_thresh <= occupied_thresh <= 1'),
    ({'image': 'missing.pgm'}, 'cannot read map image'),
])
def test_a_bad_map_file_is_refused_naming_the_field(tmp_path, meta, message):
    with pytest.raises(ValueError, match=message.replace('[', r'\[').replace(']', r'\]')):
        load_ros_map(write_map(tmp_path, np.full((3, 3), 254), **meta))


def test_a_cut_pgm_and_an_oversized_one_are_refused(tmp_path):
    (tmp_path / 'cut.pgm').write_bytes(b'P5\n4 4\n255\n' + bytes(10))
    with pytest.raises(ValueError, match='10 pixels, its header says 16'):
        read_image(tmp_path / 'cut.pgm')
    (tmp_path / 'big.pgm').write_bytes(b'P5\n3000 2\n255\n' + bytes(6000))
    with pytest.raises(ValueError, match='3000 x 2 pixels: at most 1000 a side'):
        read_image(tmp_path / 'big.pgm', max_side=1000)


def test_a_png_map_loads_as_its_pgm_twin(tmp_path):
    from PIL import Image

    pixels = np.array([[0, 254, 205], [254, 254, 254]], dtype=np.uint8)
    Image.fromarray(pixels).save(tmp_path / 'map.png')
    m = load_ros_map(write_map(tmp_path, pixels, image='map.png'))
    assert m.blocked.tolist() == [[False, False, False], [True, False, True]]


def slanted_wall(deg, size=40, thick=1.5):
    yy, xx = np.mgrid[0:size, 0:size] + 0.5
    a = math.radians(deg)
    across = np.abs(-(xx - 5) * math.sin(a) + (yy - 5) * math.cos(a))
    along = (xx - 5) * math.cos(a) + (yy - 5) * math.sin(a)
    return (across < thick) & (along > 0) & (along < 30)


def test_a_free_grid_traces_to_its_four_walls_in_metres():
    segments = wall_segments(np.zeros((20, 40), bool), resolution=0.05, origin=(1.0, 2.0, 0.0))
    assert sorted(segments.tolist()) == [[1.0, 2.0, 3.0, 2.0], [1.0, 3.0, 1.0, 2.0],
                                         [3.0, 2.0, 3.0, 3.0], [3.0, 3.0, 1.0, 3.0]]


@pytest.mark.parametrize('deg', [30, 45, 60])
def test_a_rasterised_slanted_wall_traces_to_one_plane_a_side(deg):
    segments = wall_segments(slanted_wall(deg))[4:]  # the grid's own four walls first
    length = np.hypot(segments[:, 2] - segments[:, 0], segments[:, 3] - segments[:, 1])
    sides = segments[length > 20]
    assert len(sides) == 2  # one segment for each face of the wall, not a staircase
    angles = np.degrees(np.arctan2(sides[:, 3] - sides[:, 1], sides[:, 2] - sides[:, 0])) % 180
    assert np.abs(angles - deg).max() < 1.0, angles  # the fitted lines, not the staircase


def test_a_ros_map_with_a_slanted_wall_gives_it_as_one_segment(tmp_path):
    blocked = slanted_wall(30)
    pixels = np.where(blocked, 0, 254)[::-1]  # the image's top row is the map's top
    m = load_ros_map(write_map(tmp_path, pixels, origin=[-1.0, -2.0, 0.0]))
    assert (m.blocked == blocked).all()
    segments = wall_segments(m.blocked, m.resolution, m.origin)[4:]  # the map's border first
    length = np.hypot(segments[:, 2] - segments[:, 0], segments[:, 3] - segments[:, 1])
    assert (length > 20 * 0.05).sum() == 2


def test_a_ros_map_is_a_grid_map_in_the_worlds_cells(tmp_path):
    from fql_sim.maps import load_map

    # 0.05 m pixels, one blocked pixel at column 5, row 2 from the bottom: in 0.1 m cells
    # it is cell (1, 2); load_map walls the outer ring of cells.
    pixels = np.full((8, 12), 254)
    pixels[8 - 1 - 2, 5] = 0
    grid = load_map(write_map(tmp_path, pixels), cell_m=0.1)
    assert grid.shape == (4, 6)
    assert np.argwhere(grid[1:-1, 1:-1] == 1).tolist() == [[0, 1]]
    coarse = load_map(write_map(tmp_path, pixels, resolution=0.2), cell_m=0.1)
    assert coarse.shape == (16, 24)
    assert np.argwhere(coarse[1:-1, 1:-1] == 1).tolist() == [[3, 9], [3, 10], [4, 9], [4, 10]]


def test_a_rotated_ros_map_is_refused_for_the_grid_world(tmp_path):
    from fql_sim.maps import load_map

    with pytest.raises(ValueError, match='its origin has yaw 0.5'):
        load_map(write_map(tmp_path, np.full((4, 4), 254), origin=[0.0, 0.0, 0.5]))
