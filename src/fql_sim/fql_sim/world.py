"""The 40x40 grid world of the paper, with a Gymnasium-style API (no gym needed).

Two motion modes. `grid` (the paper's): the robot is a particle on a cell centre with
one of `360 / turn_deg` headings; forward moves it `forward_cells` cells along the
heading (rounded to the grid), turns rotate it in place; the sonar and contact
distances come from ray tables computed once per map, so a step is a few lookups.
`continuous` (the gait's): a disc with a continuous pose, strides and turns of the
gait's sizes, sonar rays cast at every step (fql_sim.motion).
"""

import math
from dataclasses import dataclass, field

import numpy as np

from fql_sim import motion
from fql_sim.maps import generate_map, load_map
from fql_sim.rays import ray_hits
from fql_sim.sonar import FaultDraws, add_faults, contact_reading, heard, sonar_rays
from fql_sonar import Action
from fql_sonar.reward import sonar_reward, step_reward


@dataclass(frozen=True)
class WorldConfig:
    size: int = 40
    cell_m: float = 0.1
    clusters: int = 8
    cluster_radius: float = 3.0
    density: float = 0.7
    map_path: str | None = None
    new_map_on_reset: bool = False
    sonar_angles_deg: tuple[float, ...] = (45.0, 0.0, -45.0)  # left, front, right
    # The sonar model; SONAR_PRESETS names sets of these (fql_sim.sonar).
    cone_deg: float = 0.0  # beam width: 0 casts one ray, else cone_rays across the cone
    cone_rays: int = 3  # rays that sample a cone; the nearest echo wins
    specular_deg: float = 90.0  # a flat face met past this incidence sends no echo back
    min_range_m: float = 0.02
    max_range_m: float = 2.5
    noise_m: float = 0.0  # std dev of Gaussian range noise
    dropout: float = 0.0  # probability that a reading is lost (+inf: no echo)
    crosstalk: float = 0.0  # probability of a spurious short reading (another ping heard)
    quantum_m: float = 0.0  # readings rounded to this (0.01: the sonar line's whole cm)
    contact_loss: float = 0.0  # probability that at contact the front hears nothing (+inf), not 0
    # Motion; MOTIONS (fql_sim.motion) names sets of these.
    motion: str = 'grid'  # grid (the paper's) or continuous (the gait's)
    turn_deg: float = 45.0
    forward_cells: int = 1  # grid: cells of one forward step
    stride_m: float = 0.04  # continuous: one forward step (the gait's stride)
    body_radius_m: float = 0.05  # continuous: the robot's disc (grid: half a cell)
    max_steps: int = 100
    fuzzy_reward: bool = True
    collision_penalty: float = -100.0
    # Subtracted from a turn's reward. 0 is the paper's reward, under which spinning in
    # place is optimal (see docs/results.md); 2 makes the learned policies move.
    turn_cost: float = 2.0

    def __post_init__(self):
        checks = [
            (self.cell_m > 0, 'cell_m must be > 0'),
            (0 <= self.min_range_m < self.max_range_m, 'need 0 <= min_range_m < max_range_m'),
            (self.noise_m >= 0, 'noise_m must be >= 0'),
            (0 <= self.dropout <= 1, 'dropout must be in [0, 1]'),
            (0 < self.turn_deg <= 180, 'turn_deg must be in (0, 180]'),
            (_whole(360.0 / self.turn_deg), 'turn_deg must divide 360'),
            (self.forward_cells >= 1, 'forward_cells must be >= 1'),
            (self.motion in motion.MOTIONS, f'motion must be one of {sorted(motion.MOTIONS)}'),
            (0 < self.stride_m <= self.cell_m, 'stride_m must be in (0, cell_m]'),
            (0 < self.body_radius_m <= self.cell_m, 'body_radius_m must be in (0, cell_m]'),
            (self.max_steps >= 1, 'max_steps must be >= 1'),
            (self.cone_deg >= 0, 'cone_deg must be >= 0'),
            (self.cone_rays >= 1, 'cone_rays must be >= 1'),
            (0 <= self.specular_deg <= 90, 'specular_deg must be in [0, 90]'),
            (0 <= self.crosstalk <= 1, 'crosstalk must be in [0, 1]'),
            (self.quantum_m >= 0, 'quantum_m must be >= 0'),
            (0 <= self.contact_loss <= 1, 'contact_loss must be in [0, 1]'),
            (self.turn_cost >= 0, 'turn_cost must be >= 0'),
            (len(self.sonar_angles_deg) == 3, 'need three sonar angles (left, front, right)'),
        ]
        for ok, message in checks:
            if not ok:
                raise ValueError(f'WorldConfig: {message}')

    @property
    def noisy(self):
        """Readings vary between visits of a pose (noise, dropouts or crosstalk)."""
        return self.noise_m > 0 or self.dropout > 0 or self.crosstalk > 0

    @property
    def continuous(self):
        return self.motion == 'continuous'

    @property
    def headings(self):
        return round(360.0 / self.turn_deg)


def _whole(x):
    return abs(x - round(x)) < 1e-9


@dataclass
class WorldMap:
    """A grid and, for grid motion, its ray tables; shared by worlds on the same map."""

    grid: np.ndarray
    config: WorldConfig
    sonar_m: np.ndarray = field(init=False)  # (headings, 3, H, W) ranges in metres
    moves: np.ndarray = field(init=False)  # (headings, 2) cell offsets (di, dj)
    blocked: np.ndarray = field(init=False)  # (headings, H, W) forward would collide

    def __post_init__(self):
        cfg = self.config
        self.free_cells = np.argwhere(self.grid == 0)
        # Where episodes start. A disc on a cell centre touches its neighbours' faces, and
        # the gait's first push may shift it a little: continuous starts keep a free ring.
        self.start_cells = self.free_cells
        if cfg.continuous:
            ring = np.pad(self.grid, 1, constant_values=1)
            h, w = self.grid.shape
            clear = ~np.any([ring[1 + di:1 + di + h, 1 + dj:1 + dj + w] == 1
                             for di in (-1, 0, 1) for dj in (-1, 0, 1)], axis=0)
            if clear.any():
                self.start_cells = np.argwhere(clear)
        # At contact the sonars that look along the heading read 0 (too close).
        self.contact = np.abs(np.asarray(cfg.sonar_angles_deg)) < 1e-9
        if not cfg.continuous:  # continuous motion casts its rays at every step
            self._tables()

    def _tables(self):
        cfg = self.config
        heading = np.radians(cfg.turn_deg) * np.arange(cfg.headings)
        rays = sonar_rays(cfg, heading)  # (headings, 3, cone rays)
        # Cast each direction once: sonars of one heading look where others' front does.
        angles = np.concatenate([rays.ravel(), heading])
        keys = np.round(np.mod(angles, 2 * np.pi), 9) % np.round(2 * np.pi, 9)
        _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
        max_cells = cfg.max_range_m / cfg.cell_m
        dist, kind = ray_hits(self.grid, angles[first], max_cells + 2 * cfg.forward_cells)
        table, kind = dist[inverse], kind[inverse]
        n_sonar = rays.size
        shape = rays.shape + self.grid.shape
        self.sonar_m = heard(table[:n_sonar].reshape(shape), kind[:n_sonar].reshape(shape),
                             rays, cfg, axis=2)
        steps = cfg.forward_cells * np.stack([np.sin(heading), np.cos(heading)], axis=1)
        self.moves = np.rint(steps).astype(int)
        step_len = np.hypot(self.moves[:, 0], self.moves[:, 1])
        self.blocked = table[n_sonar:] < step_len[:, None, None]
        # Without noise a pose always reads the same, so its sonar reward is a lookup.
        self.sonar_rewards = sonar_reward(self.sonar_m.transpose(0, 2, 3, 1),
                                          cfg.min_range_m, cfg.max_range_m)

    def reward(self, obs_m, collided, turned, heading, i, j):
        """The step reward at pose (heading, i, j); obs_m, what the robot read there,
        counts when readings vary between visits (noise, continuous poses)."""
        cfg = self.config
        if cfg.noisy or cfg.continuous:
            sonar = sonar_reward(obs_m, cfg.min_range_m, cfg.max_range_m)
        else:
            sonar = self.sonar_rewards[heading, i, j]
        return step_reward(sonar, collided, turned, cfg.fuzzy_reward, cfg.collision_penalty,
                           cfg.turn_cost)


def make_map(config, rng):
    if config.map_path:
        grid = load_map(config.map_path)
    else:
        c = config
        grid = generate_map(rng, c.size, c.clusters, c.cluster_radius, c.density)
    return WorldMap(grid, config)


def random_start(rng, free_cells, headings):
    """A free cell and a heading index, uniform. Scaled floats: a quarter of
    the cost of `rng.integers`, which dominates the batched world's resets."""
    return free_cells[int(rng.random() * len(free_cells))], int(rng.random() * headings)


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
            self._sonar = np.ascontiguousarray(world_map.sonar_m.transpose(0, 2, 3, 1))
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
        truncated = not collided and self.steps >= self.config.max_steps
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
        if action not in (Action.FORWARD, Action.TURN_LEFT, Action.TURN_RIGHT):
            raise ValueError(f'unknown action {action!r}')
        turned = action != Action.FORWARD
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
        if action == Action.TURN_LEFT:
            return self.cell, (h + 1) % self.config.headings, False
        if action == Action.TURN_RIGHT:
            return self.cell, (h - 1) % self.config.headings, False
        i, j = self.cell
        if self.map.blocked[h, i, j]:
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
