"""Occupancy maps: 0 free, 1 obstacle, walls on the border.

Row i, column j is the cell whose centre is at x = (j + 0.5) * cell, y = (i + 0.5) * cell.
"""

from pathlib import Path

import numpy as np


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
    grid = np.zeros((size, size), dtype=np.uint8)
    rows, cols = np.mgrid[0:size, 0:size]
    for _ in range(clusters):
        ci, cj = rng.uniform(1, size - 1, size=2)
        blob = (rows - ci) ** 2 + (cols - cj) ** 2 <= cluster_radius**2
        grid[blob & (rng.random((size, size)) < density)] = 1
    return with_walls(grid)


def load_map(path):
    """A map from .npy or plain text (rows of 0/1, optionally space separated).

    Border walls are added. Raises ValueError naming the file on bad content.
    """
    path = Path(path)
    try:
        if path.suffix == '.npy':
            grid = np.load(path, allow_pickle=False)
        else:
            rows = [line.replace(' ', '').replace(',', '') for line in path.read_text().split('\n')]
            rows = [r for r in rows if r and not r.startswith('#')]
            if len({len(r) for r in rows}) > 1:
                raise ValueError('rows differ in length')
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
