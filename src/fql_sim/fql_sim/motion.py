"""Continuous poses: the robot as a disc that strides and turns as the CR-6's gait does.

x, y (metres) and the heading (radians) are floats. A forward step moves the disc
`stride_m` along its heading unless the disc would then overlap an occupied cell: it
stops at contact. A turn rotates it in place by `turn_deg`. The sonars are cast from
the centre of the disc, against the grid, at every step. Arrays hold one row per
world, so the single world and the batched one run the same code.
"""

import numpy as np

from fql_sim.rays import cast
from fql_sim.sonar import heard, sonar_rays
from fql_sonar import Action

# Named motion modes; `continuous` takes its sizes from the driver's gait (GaitConfig:
# 4 cm strides, 15 degrees per push). `grid` is the paper's world, used by its figures.
MOTIONS = {
    'grid': dict(motion='grid', turn_deg=45.0),
    'continuous': dict(motion='continuous', turn_deg=15.0, stride_m=0.04),
}

# (WorldConfig field, type, lowest, highest, what it does), as fql_sim.sonar.SONAR_EFFECTS.
MOTION_SIZES = [
    ('turn_deg', float, 1.0, 180.0, 'one turn, degrees (must divide 360)'),
    ('forward_cells', int, 1, 100, 'grid: cells of one forward step'),
    ('stride_m', float, 0.001, 10.0, 'continuous: one forward step, m'),
    ('body_radius_m', float, 0.001, 10.0, "continuous: the robot's radius, m"),
]


def motion(name):
    """The WorldConfig fields of a named motion mode; KeyError names the choices."""
    try:
        return dict(MOTIONS[name])
    except KeyError:
        raise KeyError(f'motion must be one of {sorted(MOTIONS)}, got {name!r}') from None


def action_motion(config, actions):
    """(forward metres, turn radians) of each action, arrays like `actions`."""
    a = np.asarray(actions)
    turn = np.radians(config.turn_deg)
    forward = np.where(a == Action.FORWARD, config.stride_m, 0.0)
    return forward, np.select([a == Action.TURN_LEFT, a == Action.TURN_RIGHT], [turn, -turn], 0.0)


def sense(grid, config, x, y, theta, row0=0):
    """Deterministic readings (N, 3) in metres of robots at x, y, theta (N,). row0:
    where each robot's map starts in a stack of maps (fql_sim.rays.cast)."""
    angles = sonar_rays(config, theta)  # (N, 3, cone rays)
    c = config.cell_m
    dist, kind = cast(grid, (x / c)[:, None, None], (y / c)[:, None, None], angles,
                      config.max_range_m / c, np.asarray(row0)[..., None, None],
                      edge=config.edge_m / c)
    return heard(dist.reshape(angles.shape), kind.reshape(angles.shape), angles, config, axis=2)


def advance(grid, config, x, y, theta, forward_m, turn_rad, row0=0):
    """Turn, then stride; a stride that would overlap an obstacle is not taken.
    Returns x, y, theta and collided (N,)."""
    theta = np.mod(theta + turn_rad, 2 * np.pi)
    nx, ny = x + forward_m * np.cos(theta), y + forward_m * np.sin(theta)
    collided = (forward_m != 0) & overlaps(grid, config, nx, ny, row0)
    return np.where(collided, x, nx), np.where(collided, y, ny), theta, collided


def heading_index(config, theta):
    """The heading index nearest theta (exact after whole turns)."""
    return np.rint(np.asarray(theta) / np.radians(config.turn_deg)).astype(int) % config.headings


def cell_of(config, x, y):
    """(rows, columns) of the cells under points x, y in metres."""
    c = config.cell_m
    return np.floor(np.asarray(y) / c).astype(int), np.floor(np.asarray(x) / c).astype(int)


def overlaps(grid, config, x, y, row0=0):
    """The disc of radius body_radius_m at x, y (N,) overlaps an occupied cell (N,).

    The radius is at most a cell, so only the 3x3 cells around the centre can touch."""
    c = config.cell_m
    u, v = x / c, y / c
    r = config.body_radius_m / c
    j0, i0 = np.floor(u).astype(int), np.floor(v).astype(int)
    d = np.arange(-1, 2)
    row0 = np.broadcast_to(row0, i0.shape)[:, None, None]
    i = i0[:, None, None] + d[None, :, None]
    j = j0[:, None, None] + d[None, None, :]
    # Distance from the centre to the nearest point of each cell square.
    gap_u = np.maximum(np.maximum(j - u[:, None, None], u[:, None, None] - (j + 1)), 0.0)
    gap_v = np.maximum(np.maximum(i - v[:, None, None], v[:, None, None] - (i + 1)), 0.0)
    h, w = grid.shape
    occupied = grid[np.clip(i + row0, 0, h - 1), np.clip(j, 0, w - 1)] == 1
    # The tolerance lets a disc of half a cell sit on a cell centre, as grid motion does.
    touch = (gap_u**2 + gap_v**2 < r * r - 1e-9) & occupied
    return touch.any(axis=(1, 2))
