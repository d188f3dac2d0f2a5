"""The 40x40 grid world of the paper, with a Gymnasium-style API (no gym needed).

Two motion modes. `grid` (the paper's): the robot is a particle on a cell centre with
one of `360 / turn_deg` headings; forward moves it `forward_cells` cells along the
heading (rounded to the grid), turns rotate it in place; the sonar and contact
distances come from ray tables computed once per map, so a step is a few lookups.
`continuous` (the gait's): a disc with a continuous pose, strides and turns of the
gait's sizes, sonar rays cast at every step (fql_sim.motion).
"""

import math

import numpy as np

from fql_sim import motion
from fql_sim.config import WorldConfig
from fql_sim.maps import make_map, random_start
from fql_sim.sonar import FaultDraws, add_faults, contact_reading
from fql_sonar.actions import FORWARD, TURN_LEFT, TURN_RIGHT


class GridWorld:
    """One world. `reset(*, seed=None) -> (obs, info)`,
    `step(action) -> (obs, reward, terminated, truncated, info)`; obs is the
    (left, front, right) ranges in metres, shape (3,), +inf past max range.

    The pose is `cell` and the heading index `heading` in grid motion; in continuous
    motion, `xy` (metres) and `theta` (radians), with `cell` and `heading` the nearest
    cell and heading index."""

    def __init__(self, config=None, seed=None, world_map=None):
        self.config = config or WorldConfig()
        self.rng = np.random.default_rng(seed)
        self.faults = FaultDraws([self.rng])
        self.map = world_map or make_map(self.config, self.rng)
        self.cell = (0, 0)
        self.heading = 0
        self.xy = np.zeros(2)
        self.theta = 0.0
        self.steps = 0

    @property
    def map(self):
        return self._map

    @map.setter
    def map(self, world_map):
        # Python scalars and row-major views: a grid step is a handful of lookups.
        self._map = world_map
        if not self.config.continuous:
            self._sonar, self._blocked = world_map.tables.sonar_m, world_map.tables.blocked
            self._moves = [tuple(int(v) for v in m) for m in world_map.moves]

    @property
    def grid(self):
        return self.map.grid

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self.rng = np.random.default_rng(seed)
            self.faults = FaultDraws([self.rng])
        if (options or {}).get('new_map') or self.config.new_map_on_reset:
            self.map = make_map(self.config, self.rng)
        cell, heading = random_start(self.rng, self.map.start_cells, self.config.headings)
        obs = self.place(cell, heading)
        return obs, self._info(False)

    def place(self, cell, heading):
        """Put the robot on the centre of a free cell (i, j), heading index `heading`."""
        i, j = int(cell[0]), int(cell[1])
        if self.map.grid[i, j]:
            raise ValueError(f'cell {cell} is an obstacle')
        self.heading = int(heading) % self.config.headings
        if self.config.continuous:
            c = self.config.cell_m
            return self.set_pose((j + 0.5) * c, (i + 0.5) * c,
                                 math.radians(self.config.turn_deg) * self.heading)
        self.cell = (i, j)
        self.steps = 0
        return self.observe()

    def set_pose(self, x, y, theta):
        """Continuous motion: put the robot at (x, y) metres, heading theta radians."""
        if not self.config.continuous:
            raise ValueError('set_pose needs motion=continuous; use place() on the grid')
        if motion.overlaps(self.grid, self.config, np.array([x]), np.array([y]))[0]:
            raise ValueError(f'the robot at ({x}, {y}) overlaps an obstacle')
        self.xy = np.array([x, y], dtype=float)
        self.theta = float(np.mod(theta, 2 * np.pi))
        self.cell = self._cell_of(self.xy)
        self.steps = 0
        return self.observe()

    def step(self, action):
        obs, reward, collided = self._commit(self._transition(action))
        self.steps += 1
        truncated = not collided and self.steps >= self.config.steps_per_episode
        return obs, reward, collided, truncated, self._info(collided)

    def move(self, forward_m, turn_rad):
        """Continuous motion: a turn then a stride of any size (the emulator's gait).
        Returns (obs, collided); no reward, no step count."""
        fwd, turn = np.array([float(forward_m)]), np.array([float(turn_rad)])
        obs, _, collided = self._commit(self._continuous(fwd, turn, turned=False))
        return obs, collided

    def peek(self, action):
        """What `step(action)` would give, without moving: (obs, reward, terminated).

        Used by the `paper_probe` agent, which tries actions in a copy of the world.
        """
        return self._transition(action)[1:]

    def observe(self):
        """The readings at the current pose: a new ping, with new faults."""
        if self.config.continuous:
            x, y = self.xy[:1], self.xy[1:]
            return self._ping(motion.sense(self.grid, self.config, x, y,
                                           np.array([self.theta]))[0])
        return self._ping(self._sonar[self.heading, self.cell[0], self.cell[1]].copy())

    def _ping(self, obs):
        if not self.config.noisy:
            return obs
        return add_faults(obs, self.config, self.faults.take(np.zeros(1, dtype=int))[0])

    def _commit(self, transition):
        pose, obs, reward, collided = transition
        if self.config.continuous:
            self.xy, self.theta = pose
            self.cell = self._cell_of(self.xy)
            self.heading = int(motion.heading_index(self.config, self.theta))
        else:
            self.cell, self.heading = pose
        return obs, reward, collided

    def _transition(self, action):
        """(new pose, obs, reward, collided) of an action, not yet taken."""
        if action not in (FORWARD, TURN_LEFT, TURN_RIGHT):
            raise ValueError(f'unknown action {action!r}')
        turned = action != FORWARD
        if self.config.continuous:
            return self._continuous(*motion.action_motion(self.config, [action]), turned)
        cell, heading, collided = self._move(action)
        obs = self._ping(self._sonar[heading, cell[0], cell[1]].copy())
        if collided:
            obs[self.map.contact] = contact_reading(self.config, self.rng)
        reward = float(self.map.reward(obs, collided, turned, heading, *cell))
        return (cell, heading), obs, reward, collided

    def _continuous(self, forward_m, turn_rad, turned):
        x, y, theta, collided = motion.advance(self.grid, self.config, self.xy[:1],
                                               self.xy[1:], np.array([self.theta]),
                                               forward_m, turn_rad)
        obs = self._ping(motion.sense(self.grid, self.config, x, y, theta)[0])
        collided = bool(collided[0])
        if collided:
            obs[self.map.contact] = contact_reading(self.config, self.rng)
        reward = float(self.map.reward(obs, collided, turned, 0, 0, 0))
        return (np.array([x[0], y[0]]), float(theta[0])), obs, reward, collided

    def _move(self, action):
        h = self.heading
        if action == TURN_LEFT:
            return self.cell, (h + 1) % self.config.headings, False
        if action == TURN_RIGHT:
            return self.cell, (h - 1) % self.config.headings, False
        i, j = self.cell
        if self._blocked[h, i, j]:
            return self.cell, h, True  # stops at contact
        di, dj = self._moves[h]
        return (i + di, j + dj), h, False

    def _cell_of(self, xy):
        i, j = motion.cell_of(self.config, xy[0], xy[1])
        return int(i), int(j)

    def pose(self):
        """(x, y, heading) in metres and radians, REP 103 (x along columns)."""
        if self.config.continuous:
            return float(self.xy[0]), float(self.xy[1]), self.theta
        i, j = self.cell
        c = self.config.cell_m
        return ((j + 0.5) * c, (i + 0.5) * c, math.radians(self.config.turn_deg * self.heading))

    def _info(self, collided):
        return {'collision': collided, 'pose': self.pose(), 'cell': self.cell, 'steps': self.steps}
