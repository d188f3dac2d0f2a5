"""The grid motion's tables: at every heading of a cell, what the sonars read and whether
a step forward collides, built for the cells asked for.

A map's tables (WorldMap) take every cell at once; the batched world fills only the
cells its robots reach, so an episode on a new map pays for the cells it visits. Both
go through `cell_tables`, so the numbers are the same either way.
"""

import functools
from dataclasses import dataclass

import numba
import numpy as np

from fql_sim.rays import cast_one, incidence_deg
from fql_sim.sonar import metres, sonar_rays
from fql_sonar.reward import sonar_reward


@dataclass(frozen=True)
class Geometry:
    """The rays of a config's poses, each distinct direction cast once: the sonars of one
    heading look where other headings' front sonar does."""

    dx: np.ndarray  # (U,) cos and sin of each distinct direction
    dy: np.ndarray
    sonar_ray: np.ndarray  # (K, 3, C) each sonar ray's direction, an index into dx
    echo: np.ndarray  # (K, 3, C, 3) an echo returns from a hit of each kind (rays.X_FACE ...)
    forward_ray: np.ndarray  # (K,) the heading's direction
    max_cells: float
    moves: np.ndarray  # (K, 2) cell offsets (di, dj) of a step forward
    step_cells: np.ndarray  # (K,) its length: forward collides if the wall is nearer


@functools.lru_cache(maxsize=16)
def geometry(config):
    heading = np.radians(config.turn_deg) * np.arange(config.headings)
    rays = sonar_rays(config, heading)  # (K, 3, C)
    angles = np.concatenate([rays.ravel(), heading])
    keys = np.round(np.mod(angles, 2 * np.pi), 9) % np.round(2 * np.pi, 9)
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    kinds = np.arange(3)
    echo = incidence_deg(np.repeat(rays.ravel(), 3), np.tile(kinds, rays.size))
    steps = config.forward_cells * np.stack([np.sin(heading), np.cos(heading)], axis=1)
    moves = np.rint(steps).astype(int)
    return Geometry(
        dx=np.cos(angles[first]), dy=np.sin(angles[first]),
        sonar_ray=inverse[:rays.size].reshape(rays.shape),
        echo=(echo <= config.specular_deg + 1e-9).reshape(rays.shape + (3,)),
        forward_ray=inverse[rays.size:],
        max_cells=config.max_range_m / config.cell_m + 2 * config.forward_cells,
        moves=moves, step_cells=np.hypot(moves[:, 0], moves[:, 1]))


def cell_tables(grid, config, rows, cols, row0=0):
    """At every heading of cells (rows, cols) of grid (maps stacked in one grid: row0
    shifts each cell's rows): readings in metres (n, K, 3), forward collides (n, K) and
    the sonar reward (n, K)."""
    g = geometry(config)
    rows, cols, row0 = (np.ascontiguousarray(x, dtype=np.int64)
                        for x in np.broadcast_arrays(rows, cols, row0))
    k = len(g.forward_ray)
    nearest = np.empty((len(rows), k, 3))
    ahead = np.empty((len(rows), k))
    _nearest(np.ascontiguousarray(grid, dtype=np.uint8), rows, cols, row0, g.dx, g.dy,
             g.max_cells, g.sonar_ray, g.echo, g.forward_ray, nearest, ahead)
    sonar = metres(nearest, config)
    return sonar, ahead < g.step_cells, sonar_reward(sonar, config.min_range_m,
                                                     config.max_range_m)


@numba.njit(cache=True, nogil=True)
def _nearest(grid, rows, cols, row0, dx, dy, max_cells, sonar_ray, echo, forward_ray,
             nearest, ahead):
    """Each sonar's nearest echo in cells, and the distance ahead, at every heading."""
    dist = np.empty(dx.shape[0])
    kind = np.empty(dx.shape[0], dtype=np.int64)
    headings, cone = sonar_ray.shape[0], sonar_ray.shape[2]
    for n in range(rows.shape[0]):
        u, v = cols[n] + 0.5, rows[n] + 0.5
        for r in range(dx.shape[0]):
            dist[r], kind[r] = cast_one(grid, u, v, dx[r], dy[r], max_cells, row0[n])
        for k in range(headings):
            for s in range(3):
                best = np.inf
                for c in range(cone):
                    r = sonar_ray[k, s, c]
                    if echo[k, s, c, kind[r]] and dist[r] < best:
                        best = dist[r]
                nearest[n, k, s] = best
            ahead[n, k] = dist[forward_ray[k]]
