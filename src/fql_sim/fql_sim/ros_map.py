"""ROS map files as map_server writes them (Nav2, slam_toolbox, gmapping): a YAML file
naming an image (PGM or PNG) and its `resolution` (m a pixel), `origin` (x, y, yaw of
the lower-left pixel), `negate`, `occupied_thresh`, `free_thresh` and `mode`.

A pixel's occupancy is p = (255 - value) / 255, or value / 255 with negate (map_server's
rule): occupied above occupied_thresh, free below free_thresh, unknown between. Unknown
counts as an obstacle: the robot is never sent where nobody has looked.
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

MODES = ('trinary', 'scale', 'raw')


@dataclass(frozen=True)
class RosMap:
    """blocked (H, W) bool, row 0 the map's bottom (the image's last row), so that
    cell (i, j) spans x origin_x + [j, j + 1] * resolution and y the same with i."""

    blocked: np.ndarray
    resolution: float
    origin: tuple  # x, y, yaw


def load_ros_map(path, max_side=None):
    """A RosMap from a map_server YAML; ValueError naming the file and the field."""
    path = Path(path)
    try:
        meta = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        raise ValueError(f'cannot read ROS map {path}: {err}') from None
    if not isinstance(meta, dict):
        raise ValueError(f'ROS map {path}: expected a mapping with image, resolution, origin')
    where = f'ROS map {path}: '
    for key in ('image', 'resolution', 'origin'):
        if key not in meta:
            raise ValueError(f'{where}missing {key}')
    resolution = _number(meta, 'resolution', where)
    if resolution <= 0:
        raise ValueError(f'{where}resolution must be > 0, got {resolution}')
    origin = meta['origin']
    if not (isinstance(origin, list) and len(origin) == 3
            and all(isinstance(v, int | float) and np.isfinite(v) for v in origin)):
        raise ValueError(f'{where}origin must be [x, y, yaw], got {origin!r}')
    occupied, free = (_number(meta, k, where, d) for k, d in
                      (('occupied_thresh', 0.65), ('free_thresh', 0.196)))
    if not 0 <= free <= occupied <= 1:
        raise ValueError(f'{where}need 0 <= free_thresh <= occupied_thresh <= 1')
    mode = meta.get('mode', 'trinary')
    if mode not in MODES:
        raise ValueError(f'{where}mode must be one of {", ".join(MODES)}, got {mode!r}')
    image = path.parent / str(meta['image'])
    pixels = read_image(image, max_side)
    if mode == 'raw':  # the values are occupancy in percent, 255 unknown
        p = np.where(pixels > 100, np.nan, pixels / 100.0)
    else:
        p = pixels / 255.0 if meta.get('negate', 0) else (255.0 - pixels) / 255.0
    blocked = ~(p < free) | (p > occupied)  # unknown (NaN, or between) blocks
    return RosMap(blocked[::-1].copy(), resolution, tuple(float(v) for v in origin))


def save_ros_map(path, blocked, resolution, origin=(0.0, 0.0, 0.0)):
    """path (a .yaml) and its .pgm beside it, as map_server's saver writes them: blocked
    (H, W) bool in RosMap's order, occupied 0 and free 254, map_server's thresholds."""
    path = Path(path)
    image = path.with_suffix('.pgm')
    rows, cols = blocked.shape
    pixels = np.where(np.asarray(blocked, dtype=bool)[::-1], 0, 254).astype(np.uint8)
    image.write_bytes(b'P5\n%d %d\n255\n' % (cols, rows) + pixels.tobytes())
    meta = {'image': image.name, 'mode': 'trinary', 'resolution': float(resolution),
            'origin': [float(v) for v in origin], 'negate': 0, 'occupied_thresh': 0.65,
            'free_thresh': 0.25}
    path.write_text(yaml.safe_dump(meta, sort_keys=False))


def _number(meta, key, where, default=None):
    value = meta.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise ValueError(f'{where}{key} must be a number, got {value!r}')
    return float(value)


def read_image(path, max_side=None):
    """(H, W) grey values 0-255 of a PGM (P2 or P5) or a PNG, top row first; a colour
    image is the mean of its channels, as map_server reads it."""
    try:
        data = Path(path).read_bytes()
    except OSError as err:
        raise ValueError(f'cannot read map image {path}: {err}') from None
    if data[:2] in (b'P2', b'P5'):
        pixels = _pgm(data, path)
    elif data[:8] == b'\x89PNG\r\n\x1a\n':
        from PIL import Image  # matplotlib's dependency; only PNG maps need it

        with Image.open(path) as img:
            pixels = np.asarray(img.convert('RGB') if img.mode not in ('L', 'I;16') else img,
                                dtype=float)
        if pixels.ndim == 3:
            pixels = pixels.mean(axis=2)
    else:
        raise ValueError(f'map image {path} is neither PGM (P2, P5) nor PNG')
    if max_side and max(pixels.shape) > max_side:
        raise ValueError(f'map image {path} is {pixels.shape[1]} x {pixels.shape[0]} pixels: '
                         f'at most {max_side} a side')
    return pixels


def _pgm(data, path):
    """Netpbm grey map: magic, width, height, maxval (comments after #), then pixels."""
    fields, pos = [], 2
    while len(fields) < 3:
        while pos < len(data) and data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b'#':
            pos = data.find(b'\n', pos) + 1 or len(data)
            continue
        end = pos
        while end < len(data) and not data[end:end + 1].isspace():
            end += 1
        if end == pos:
            raise ValueError(f'map image {path}: PGM header cut short')
        fields.append(data[pos:end])
        pos = end
    try:
        width, height, maxval = (int(f) for f in fields)
    except ValueError:
        raise ValueError(f'map image {path}: PGM header is not three numbers') from None
    if width < 1 or height < 1 or not 0 < maxval < 65536:
        raise ValueError(f'map image {path}: PGM size {width} x {height}, maxval {maxval}')
    if data[:2] == b'P2':
        values = np.array(data[pos:].split()[:width * height], dtype=float)
    else:
        dtype = np.dtype('>u2') if maxval > 255 else np.dtype(np.uint8)
        body = data[pos + 1:pos + 1 + width * height * dtype.itemsize]
        values = np.frombuffer(body[:len(body) // dtype.itemsize * dtype.itemsize],
                               dtype=dtype).astype(float)
    if values.size != width * height:
        raise ValueError(f'map image {path}: {values.size} pixels, its header says '
                         f'{width * height}')
    return values.reshape(height, width) * (255.0 / maxval)
