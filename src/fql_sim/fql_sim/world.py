"""The 40x40 grid world of the paper, with a Gymnasium-style API (no gym needed).

The robot is a particle on a cell centre with one of `360 / turn_deg` headings.
Forward moves it `forward_cells` cells along the heading (rounded to the grid);
turns rotate it in place. The sonar and contact distances come from a ray table
computed once per map, so a step is a few lookups.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from fql_sim.maps import generate_map, load_map
from fql_sim.rays import incidence_deg, ray_hits
from fql_sim.sonar import add_faults, quantise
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
    turn_deg: float = 45.0
    forward_cells: int = 1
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
            (self.max_steps >= 1, 'max_steps must be >= 1'),
            (self.cone_deg >= 0, 'cone_deg must be >= 0'),
            (self.cone_rays >= 1, 'cone_rays must be >= 1'),
            (0 <= self.specular_deg <= 90, 'specular_deg must be in [0, 90]'),
            (0 <= self.crosstalk <= 1, 'crosstalk must be in [0, 1]'),
            (self.quantum_m >= 0, 'quantum_m must be >= 0'),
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
    def headings(self):
        return round(360.0 / self.turn_deg)


def _whole(x):
    return abs(x - round(x)) < 1e-9


@dataclass
class WorldMap:
    """A grid and its ray tables; shared by worlds that use the same map."""

    grid: np.ndarray
    config: WorldConfig
    sonar_m: np.ndarray = field(init=False)  # (headings, 3, H, W) ranges in metres
    moves: np.ndarray = field(init=False)  # (headings, 2) cell offsets (di, dj)
    blocked: np.ndarray = field(init=False)  # (headings, H, W) forward would collide

    def __post_init__(self):
        cfg = self.config
        k = np.arange(cfg.headings)
        heading = np.radians(cfg.turn_deg) * k
        half = np.radians(cfg.cone_deg) / 2
        cone = np.linspace(-half, half, cfg.cone_rays) if half > 0 else np.zeros(1)
        offsets = np.radians(np.asarray(cfg.sonar_angles_deg))
        # Absolute angles of every ray: sonars, their cone, and the heading.
        angles = (heading[:, None, None] + offsets[None, :, None] + cone).ravel()
        angles = np.concatenate([angles, heading])
        keys = np.round(np.mod(angles, 2 * np.pi), 9) % np.round(2 * np.pi, 9)
        _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
        max_cells = cfg.max_range_m / cfg.cell_m
        dist, kind = ray_hits(self.grid, angles[first], max_cells + 2 * cfg.forward_cells)
        table, kind = dist[inverse], kind[inverse]
        n_sonar = cfg.headings * 3 * len(cone)
        # Specular reflection: a smooth face met at a shallow angle sends the ping away.
        echo = incidence_deg(angles[:n_sonar], kind[:n_sonar]) <= cfg.specular_deg + 1e-9
        heard = np.where(echo, table[:n_sonar], np.inf)
        sonar = heard.reshape(cfg.headings, 3, len(cone), *self.grid.shape).min(axis=2)
        sonar_m = quantise(sonar * cfg.cell_m, cfg.quantum_m)
        self.sonar_m = np.where(sonar_m > cfg.max_range_m, np.inf, sonar_m)
        steps = cfg.forward_cells * np.stack([np.sin(heading), np.cos(heading)], axis=1)
        self.moves = np.rint(steps).astype(int)
        step_len = np.hypot(self.moves[:, 0], self.moves[:, 1])
        along = table[n_sonar:]
        self.blocked = along < step_len[:, None, None]
        self.free_cells = np.argwhere(self.grid == 0)
        # At contact the sonars that look along the heading read 0 (too close).
        self.contact = np.abs(np.asarray(cfg.sonar_angles_deg)) < 1e-9
        # Without noise a pose always reads the same, so its sonar reward is a lookup.
        self.sonar_rewards = sonar_reward(self.sonar_m.transpose(0, 2, 3, 1),
                                          cfg.min_range_m, cfg.max_range_m)

    def reward(self, obs_m, collided, turned, heading, i, j):
        """The step reward at pose (heading, i, j); obs_m, what the robot read there,
        counts only when noise makes readings vary."""
        cfg = self.config
        if cfg.noisy:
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
    (left, front, right) ranges in metres, shape (3,), +inf past max range."""

    def __init__(self, config=None, seed=None, world_map=None):
        self.config = config or WorldConfig()
        self.rng = np.random.default_rng(seed)
        self.map = world_map or make_map(self.config, self.rng)
        self.cell = (0, 0)
        self.heading = 0
        self.steps = 0

    @property
    def map(self):
        return self._map

    @map.setter
    def map(self, world_map):
        # Python scalars and row-major views: a step is a handful of lookups.
        self._map = world_map
        self._sonar = np.ascontiguousarray(world_map.sonar_m.transpose(0, 2, 3, 1))
        self._moves = [tuple(int(v) for v in m) for m in world_map.moves]

    @property
    def grid(self):
        return self.map.grid

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        if (options or {}).get('new_map') or self.config.new_map_on_reset:
            self.map = make_map(self.config, self.rng)
        cell, self.heading = random_start(self.rng, self.map.free_cells, self.config.headings)
        self.cell = (int(cell[0]), int(cell[1]))
        self.steps = 0
        return self._observe(self.cell, self.heading), self._info(False)

    def place(self, cell, heading):
        """Put the robot on a free cell (i, j) with heading index `heading`."""
        i, j = int(cell[0]), int(cell[1])
        if self.map.grid[i, j]:
            raise ValueError(f'cell {cell} is an obstacle')
        self.cell = (i, j)
        self.heading = int(heading) % self.config.headings
        self.steps = 0
        return self._observe(self.cell, self.heading)

    def step(self, action):
        self.cell, self.heading, obs, reward, collided = self._transition(action)
        self.steps += 1
        truncated = not collided and self.steps >= self.config.max_steps
        return obs, reward, collided, truncated, self._info(collided)

    def peek(self, action):
        """What `step(action)` would give, without moving: (obs, reward, terminated).

        Used by the `paper_probe` agent, which tries actions in a copy of the world.
        """
        _, _, obs, reward, collided = self._transition(action)
        return obs, reward, collided

    def _transition(self, action):
        cell, heading, collided = self._move(action)
        obs = self._observe(cell, heading)
        if collided:
            obs[self.map.contact] = 0.0
        turned = action != Action.FORWARD
        reward = float(self.map.reward(obs, collided, turned, heading, *cell))
        return cell, heading, obs, reward, collided

    def _move(self, action):
        h = self.heading
        if action == Action.TURN_LEFT:
            return self.cell, (h + 1) % self.config.headings, False
        if action == Action.TURN_RIGHT:
            return self.cell, (h - 1) % self.config.headings, False
        if action != Action.FORWARD:
            raise ValueError(f'unknown action {action!r}')
        i, j = self.cell
        if self.map.blocked[h, i, j]:
            return self.cell, h, True  # stops at contact
        di, dj = self._moves[h]
        return (i + di, j + dj), h, False

    def _observe(self, cell, heading):
        obs = self._sonar[heading, cell[0], cell[1]].copy()
        if self.config.noisy:
            obs = add_faults(obs, self.config, self.rng)
        return obs

    def pose(self):
        """(x, y, heading) in metres and radians, REP 103 (x along columns)."""
        i, j = self.cell
        c = self.config.cell_m
        return ((j + 0.5) * c, (i + 0.5) * c, math.radians(self.config.turn_deg * self.heading))

    def _info(self, collided):
        return {'collision': collided, 'pose': self.pose(), 'cell': self.cell, 'steps': self.steps}
