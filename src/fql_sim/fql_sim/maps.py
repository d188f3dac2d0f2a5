"""Occupancy maps: 0 free, 1 obstacle, walls on the border; and a world's map with its
tables (WorldMap), shared by the worlds that run on it.

Row i, column j is the cell whose centre is at x = (j + 0.5) * cell, y = (i + 0.5) * cell.
"""

import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np

from fql_sim import pcg64
from fql_sim.config import WorldConfig
from fql_sim.rooms import BLOBS, ON_AXES, indoor_room
from fql_sim.ros_map import load_ros_map
from fql_sim.tables import cell_tables, geometry
from fql_sonar.reward import sonar_reward, step_reward


def with_walls(grid):
    grid = np.array(grid, dtype=np.uint8)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = 1
    return grid


def generate_map(rng, size=40, clusters=8, cluster_radius=3.0, density=0.7):
    """Clustered random obstacles (the paper's Fig. 4): `clusters` blobs of
    radius `cluster_radius` cells, each cell inside a blob filled with
    probability `density`. Returns (size, size) uint8 with border walls."""
    if size < 3:
        raise ValueError(f'map size must be at least 3, got {size}')
    if not 0.0 <= density <= 1.0:
        raise ValueError(f'density must be in [0, 1], got {density}')
    # Cluster by cluster, rng.uniform(1, size - 1, size=2) for the centre, then
    # rng.random((size, size)) for the fill: rng.random((clusters, 2 + size**2)), of which
    # only the centres and the draws of cells within a blob count.
    grid = np.zeros((size, size), dtype=np.uint8)
    _fill_blobs(pcg64.state_address(rng), clusters, float(cluster_radius), density, grid)
    return with_walls(grid)


@numba.njit(cache=True, nogil=True)
def _fill_blobs(address, clusters, radius, density, grid):
    """Each cluster's cells within the radius of its centre, filled where their draw is
    below density. The draws are those of rng.random((clusters, 2 + size**2)), and the
    generator is left as that call leaves it, but only the draws that count are made: the
    generator jumps to each run of a blob's cells in a row (`pcg64.jump`). That draw was
    most of a map's time."""
    lcg, _ = pcg64.views(address)
    high, low, inc_high, inc_low = lcg[1], lcg[0], lcg[3], lcg[2]
    size, r2 = grid.shape[0], radius * radius
    per = 2 + size * size
    for c in range(clusters):
        # Draw k of the call is the output of the state k + 1 steps on.
        h, lo = pcg64.jump(high, low, inc_high, inc_low, c * per + 1)
        row = 1.0 + (size - 2.0) * pcg64.as_double(pcg64.output(h, lo))
        h, lo = pcg64.step(h, lo, inc_high, inc_low)
        col = 1.0 + (size - 2.0) * pcg64.as_double(pcg64.output(h, lo))
        # Rows and columns a cell or more past the radius hold none of the blob.
        for i in range(max(0, int(row - radius) - 1), min(size, int(row + radius) + 2)):
            last = -2
            for j in range(max(0, int(col - radius) - 1), min(size, int(col + radius) + 2)):
                if (i - row) * (i - row) + (j - col) * (j - col) > r2:
                    continue
                if j == last + 1:  # the next draw: a row's cells in the disc are a run
                    h, lo = pcg64.step(h, lo, inc_high, inc_low)
                else:
                    h, lo = pcg64.jump(high, low, inc_high, inc_low,
                                       c * per + 3 + i * size + j)
                last = j
                if pcg64.as_double(pcg64.output(h, lo)) < density:
                    grid[i, j] = 1
    if clusters > 0:
        lcg[1], lcg[0] = pcg64.jump(high, low, inc_high, inc_low, clusters * per)


# The largest map side, in cells, generated (the sim's `size`) or loaded: a 2000 x 2000
# map takes 1.4 GB of the world's tables.
MAX_SIDE = 1000
# A text map's bytes at most: MAX_SIDE rows of MAX_SIDE space-separated digits, and room
# for comments.
MAX_TEXT_BYTES = 4 * MAX_SIDE * MAX_SIDE


def load_map(path, cell_m=0.1):
    """A map from .npy or plain text (rows of 0/1, optionally space separated), or a ROS
    map (map_server YAML and its image, fql_sim.ros_map) resampled to cells of cell_m.

    Border walls are added. Raises ValueError naming the file on bad content, or on a
    map over MAX_SIDE cells a side, before it is read whole.
    """
    path = Path(path)
    try:
        if path.suffix in ('.yaml', '.yml'):
            grid = _from_ros_map(path, cell_m)
        elif path.suffix == '.npy':
            _check_side(path, np.load(path, mmap_mode='r', allow_pickle=False).shape)
            grid = np.load(path, allow_pickle=False)
        else:
            if path.stat().st_size > MAX_TEXT_BYTES:
                raise ValueError(f'it holds {path.stat().st_size} bytes, more than a map of '
                                 f'{MAX_SIDE} x {MAX_SIDE} cells ({MAX_TEXT_BYTES})')
            rows = [line.replace(' ', '').replace(',', '') for line in path.read_text().split('\n')]
            rows = [r for r in rows if r and not r.startswith('#')]
            if len({len(r) for r in rows}) > 1:
                raise ValueError('rows differ in length')
            _check_side(path, (len(rows), len(rows[0]) if rows else 0))
            grid = np.array([[int(c) for c in r] for r in rows])
    except (OSError, ValueError) as err:
        raise ValueError(f'cannot read map {path}: {err}') from err
    if grid.ndim != 2 or min(grid.shape) < 3:
        raise ValueError(f'map {path} must be a 2-D grid of at least 3x3, got shape {grid.shape}')
    if not np.isin(grid, (0, 1)).all():
        raise ValueError(f'map {path} must hold only 0 (free) and 1 (obstacle)')
    grid = with_walls(grid)
    if not (grid == 0).any():
        raise ValueError(f'map {path} has no free cell')
    return grid


def _from_ros_map(path, cell_m):
    """The ROS map's grid in cells of cell_m: a cell is blocked where any pixel in it
    is, or where its centre's pixel is (a map coarser than the cells)."""
    m = load_ros_map(path, max_side=8 * MAX_SIDE)
    if m.origin[2] != 0.0:
        raise ValueError(f'its origin has yaw {m.origin[2]}: this world\'s grid is not '
                         'rotated; rotate the image and set the yaw to 0')
    rows, cols = m.blocked.shape
    ratio = m.resolution / cell_m
    shape = (math.ceil(rows * ratio - 1e-9), math.ceil(cols * ratio - 1e-9))
    _check_side(path, shape)
    grid = np.zeros(shape, dtype=bool)
    firsts = [np.floor(np.arange(n) * ratio + 1e-9).astype(int) for n in (rows, cols)]
    lasts = [np.minimum(np.floor((np.arange(n) + 1) * ratio - 1e-9).astype(int), k - 1)
             for n, k in zip((rows, cols), shape, strict=True)]
    for i in (firsts[0], lasts[0]):
        for j in (firsts[1], lasts[1]):
            np.logical_or.at(grid, (i[:, None], j[None, :]), m.blocked)
    centres = [np.minimum(((np.arange(k) + 0.5) / ratio).astype(int), n - 1)
               for k, n in zip(shape, (rows, cols), strict=True)]
    grid |= m.blocked[np.ix_(*centres)]
    return grid.astype(np.uint8)


def _check_side(path, shape):
    if max(shape, default=0) > MAX_SIDE:
        raise ValueError(f'its shape is {tuple(shape)}: a map has at most {MAX_SIDE} cells a '
                         'side (the sim\'s size parameter has the same limit)')


class Tables(NamedTuple):
    sonar_m: np.ndarray  # (K, H, W, 3) what the sonars read, metres
    blocked: np.ndarray  # (K, H, W) a step forward would collide
    rewards: np.ndarray  # (K, H, W) the sonar reward: without noise a pose reads the same


@dataclass
class WorldMap:
    """A grid and, for grid motion, its tables (built on first use); shared by worlds on
    the same map."""

    grid: np.ndarray
    config: WorldConfig
    soft: np.ndarray | None = None  # blocked cells of fabric: the shape world hears none
    # Every wall along a row or a column, as a family draws them: the shape world traces
    # them exactly. Straightened within a cell, a wall's one-cell step (a desk against a
    # shelf) would tilt both into one slanted face.
    on_axes: bool = False

    def __post_init__(self):
        cfg = self.config
        self.free_cells = _cells(self.grid == 0)
        # Where episodes start. A disc on a cell centre touches its neighbours' faces, and
        # the gait's first push may shift it a little: continuous starts keep a free ring.
        self.start_cells = self.free_cells
        if cfg.continuous:
            h, w = self.grid.shape
            ring = np.ones((h + 2, w + 2), dtype=bool)
            ring[1:-1, 1:-1] = self.grid == 1
            near = np.zeros((h, w), dtype=bool)
            for di in range(3):
                for dj in range(3):
                    near |= ring[di:di + h, dj:dj + w]
            if not near.all():
                self.start_cells = _cells(~near)
        # At contact the sonars that look along the heading read 0 (too close).
        self.contact = np.abs(np.asarray(cfg.sonar_angles_deg)) < 1e-9

    @functools.cached_property
    def tables(self):
        """The grid motion's Tables of every pose, built on first use."""
        h, w = self.grid.shape
        rows, cols = np.divmod(np.arange(h * w), w)
        return Tables(*(np.ascontiguousarray(np.moveaxis(x.reshape((h, w) + x.shape[1:]), 2, 0))
                        for x in cell_tables(self.grid, self.config, rows, cols)))

    @property
    def moves(self):
        return geometry(self.config).moves

    def reward(self, obs_m, collided, turned, heading, i, j):
        """The step reward at pose (heading, i, j); obs_m, what the robot read there,
        counts when readings vary between visits (noise, continuous poses)."""
        cfg = self.config
        if cfg.noisy or cfg.continuous:
            sonar = sonar_reward(obs_m, cfg.min_range_m, cfg.max_range_m)
        else:
            sonar = self.tables.rewards[heading, i, j]
        return step_reward(sonar, collided, turned, cfg.reward)


def _cells(mask):
    """np.argwhere(mask) of a 2-D mask, without its cost: (N, 2) row, column."""
    return np.column_stack(np.nonzero(mask))


def make_map(config, rng):
    c = config
    if c.map_path:
        grid = load_map(c.map_path, c.cell_m)
    elif c.map_family == BLOBS:
        grid = generate_map(rng, c.size, c.clusters, c.cluster_radius, c.density)
    else:
        grid, soft, family = indoor_room(c.map_family, rng, c.size)
        return WorldMap(grid, config, soft if c.soft_sofa else None, family in ON_AXES)
    return WorldMap(grid, config)


def random_start(rng, free_cells, headings):
    """A free cell and a heading index, uniform. Scaled floats: a quarter of
    the cost of `rng.integers`, which dominates the batched world's resets."""
    return free_cells[int(rng.random() * len(free_cells))], int(rng.random() * headings)
