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
from fql_sonar.reward import cone_rewards


@dataclass(frozen=True)
class Geometry:
    """The rays of a config's poses, each distinct direction cast once: the sonars of one
    heading look where other headings' front sonar does."""

    dx: np.ndarray  # (U,) cos and sin of each distinct direction
    dy: np.ndarray
    # The distinct cones: a sonar of one heading hears what another heading's front one
    # does, so every cone's reading and memberships are taken once (8 cones, 24 sonars).
    cone_ray: np.ndarray  # (D, C) each cone ray's direction, an index into dx
    cone_echo: np.ndarray  # (D, C, 3) an echo returns from a hit of each kind (rays.X_FACE ...)
    cone_of: np.ndarray  # (K, 3) each sonar's cone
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
    sonars = len(heading) * 3
    sonar_ray = inverse[:rays.size].reshape(sonars, -1)
    sonar_echo = (echo <= config.specular_deg + 1e-9).reshape(sonars, -1, 3)
    cones = np.concatenate([sonar_ray, sonar_echo.reshape(sonars, -1)], axis=1)
    _, cone_first, cone_of = np.unique(cones, axis=0, return_index=True, return_inverse=True)
    return Geometry(
        dx=np.cos(angles[first]), dy=np.sin(angles[first]),
        cone_ray=sonar_ray[cone_first], cone_echo=sonar_echo[cone_first],
        cone_of=cone_of.reshape(len(heading), 3), forward_ray=inverse[rays.size:],
        max_cells=config.max_range_m / config.cell_m + 2 * config.forward_cells,
        moves=moves, step_cells=np.hypot(moves[:, 0], moves[:, 1]))


def cell_tables(grid, config, rows, cols, row0=0):
    """At every heading of cells (rows, cols) of grid (maps stacked in one grid: row0
    shifts each cell's rows): readings in metres (n, K, 3), forward collides (n, K) and
    the sonar reward (n, K)."""
    g = geometry(config)
    rows, cols, row0 = (np.ascontiguousarray(x, dtype=np.int64)
                        for x in np.broadcast_arrays(rows, cols, row0))
    nearest = np.empty((len(rows), len(g.cone_ray)))
    ahead = np.empty((len(rows), len(g.forward_ray)))
    _nearest(np.ascontiguousarray(grid, dtype=np.uint8), rows, cols, row0, g.dx, g.dy,
             g.max_cells, config.edge_m / config.cell_m, g.cone_ray, g.cone_echo,
             g.forward_ray, nearest, ahead)
    cones = metres(nearest, config)
    rewards = cone_rewards(cones, g.cone_of, config.min_range_m, config.max_range_m)
    return cones[:, g.cone_of], ahead < g.step_cells, rewards


@numba.njit(cache=True, nogil=True)
def _nearest(grid, rows, cols, row0, dx, dy, max_cells, edge, cone_ray, cone_echo,
             forward_ray, nearest, ahead):
    """Each cone's nearest echo in cells, and the distance ahead at every heading."""
    dist = np.empty(dx.shape[0])
    kind = np.empty(dx.shape[0], dtype=np.int64)
    for n in range(rows.shape[0]):
        u, v = cols[n] + 0.5, rows[n] + 0.5
        for r in range(dx.shape[0]):
            dist[r], kind[r] = cast_one(grid, u, v, dx[r], dy[r], max_cells, row0[n], edge)
        for d in range(cone_ray.shape[0]):
            best = np.inf
            for c in range(cone_ray.shape[1]):
                r = cone_ray[d, c]
                if cone_echo[d, c, kind[r]] and dist[r] < best:
                    best = dist[r]
            nearest[n, d] = best
        for k in range(forward_ray.shape[0]):
            ahead[n, k] = dist[forward_ray[k]]
