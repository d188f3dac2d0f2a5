"""The robot's world as built: the CR-6's footprint (fql_sim.body) among shapes
(fql_sim.shapes), its three sonars at their mounts hearing what physics lets them
(fql_sim.echoes), the gait's strides and turns. A Gymnasium-style API, as GridWorld's.

A map of cells becomes shapes with `scene_from_grid`: its walls traced and straightened
(fql_sim.trace), so a slanted wall is one plane, and small blocks (chair and table legs)
as circles.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from fql_sim.body import touches
from fql_sim.echoes import EchoModel, echo
from fql_sim.rooms import regions
from fql_sim.shapes import shapes
from fql_sim.trace import wall_segments
from fql_sonar.actions import FORWARD, TURN_LEFT
from fql_sonar.reward import RewardConfig, sonar_reward

LEG_CELLS = 4  # a blocked region of at most this many cells is a leg: a circle


@dataclass(frozen=True)
class ShapeWorldConfig:
    stride_m: float = 0.04  # the gait's (fql_sim.motion's continuous sizes)
    turn_deg: float = 15.0
    echo: EchoModel = field(default_factory=EchoModel)
    min_range_m: float = 0.02
    noise_m: float = 0.01  # hc_sr04's (fql_sim.sonar)
    dropout: float = 0.02
    quantum_m: float = 0.01
    steps_per_episode: int = 1000
    reward: RewardConfig = field(default_factory=RewardConfig)


def scene_from_grid(grid, cell_m):
    """Shapes of a 0/1 grid (row 0 at y = 0): walls traced around the free space, and
    each blocked region of at most LEG_CELLS cells as a circle of its area."""
    grid = np.asarray(grid)
    labels = regions(1 - grid)  # the blocked regions, labelled
    counts = np.bincount(labels.ravel())
    legs = [k for k in range(1, len(counts)) if counts[k] <= LEG_CELLS]
    circles = []
    solid = grid.astype(bool).copy()
    for k in legs:
        ii, jj = np.nonzero(labels == k)
        solid[ii, jj] = False
        circles.append(((jj.mean() + 0.5) * cell_m, (ii.mean() + 0.5) * cell_m,
                        math.sqrt(len(ii) / math.pi) * cell_m))
    return shapes(segments=wall_segments(solid, cell_m), circles=circles)


class ShapeWorld:
    """`reset(*, seed=None) -> (obs, info)`, `step(action) -> (obs, reward, terminated,
    truncated, info)`; obs the (left, front, right) ranges in metres, +inf for no echo.
    starts (K, 2): where an episode may begin (a free cell's centre, say); a start whose
    footprint touches something is skipped."""

    def __init__(self, scene, footprint, mounts, starts, config=None, seed=None):
        self.scene, self.footprint, self.mounts = scene, footprint, np.asarray(mounts, float)
        self.starts = np.asarray(starts, dtype=float).reshape(-1, 2)
        self.config = config or ShapeWorldConfig()
        self.rng = np.random.default_rng(seed)
        self.pose = np.zeros(3)
        self.steps = 0

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        for _ in range(1000):
            x, y = self.starts[self.rng.integers(len(self.starts))]
            heading = self.rng.uniform(-math.pi, math.pi)
            if not touches(self.footprint, self.scene, x, y, heading):
                break
        else:
            raise ValueError('no start of 1000 tried leaves the robot clear of every shape')
        self.pose, self.steps = np.array([x, y, heading]), 0
        return self.observe(), {'collision': False}

    def step(self, action):
        x, y, heading = self.pose
        collided = False
        if action == FORWARD:
            nx = x + self.config.stride_m * math.cos(heading)
            ny = y + self.config.stride_m * math.sin(heading)
            collided = touches(self.footprint, self.scene, nx, ny, heading)
            if not collided:
                self.pose = np.array([nx, ny, heading])
        else:
            turn = math.radians(self.config.turn_deg) * (1 if action == TURN_LEFT else -1)
            new = (heading + turn + math.pi) % (2 * math.pi) - math.pi
            collided = touches(self.footprint, self.scene, x, y, new)  # a leg swings in
            if not collided:
                self.pose = np.array([x, y, new])
        self.steps += 1
        obs = self.observe()
        paid = self.config.reward
        reward = paid.collision_penalty if collided else float(sonar_reward(
            obs, self.config.min_range_m, self.config.echo.max_range_m)) - (
            paid.turn_cost if action != FORWARD else 0.0)
        truncated = not collided and self.steps >= self.config.steps_per_episode
        return obs, reward, collided, truncated, {'collision': collided}

    def observe(self):
        """The three sonars' readings at their mounts, with the ping's noise and loss."""
        x, y, heading = self.pose
        c, s = math.cos(heading), math.sin(heading)
        obs = np.empty(3)
        for k, (mx, my, yaw_deg) in enumerate(self.mounts):
            r, _ = echo(self.scene, self.config.echo, x + c * mx - s * my, y + s * mx + c * my,
                        heading + math.radians(yaw_deg))
            obs[k] = r
        cfg = self.config
        heard = np.isfinite(obs)
        obs[heard] = np.maximum(obs[heard] + cfg.noise_m * self.rng.standard_normal(
            heard.sum()), 0.0)
        obs[self.rng.random(3) < cfg.dropout] = np.inf
        if cfg.quantum_m > 0:
            obs[np.isfinite(obs)] = np.round(obs[np.isfinite(obs)] / cfg.quantum_m) * cfg.quantum_m
        return obs
