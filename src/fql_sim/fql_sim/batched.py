"""N independent grid worlds stepped at once with numpy, for the experiments.

Both motion modes: grid (flat ray tables) and continuous (the maps stacked in one
grid, every world's rays cast in one call).

World n behaves exactly like `GridWorld(config, seed=seeds[n])` (or with
`world_map=maps[n]`) that is reset whenever its episode ends: the batched world
resets it in the same step (Gymnasium's same-step autoreset). `step` returns the
observations to act on next; `info['final_obs']` holds those that ended episodes.
"""

import numpy as np

from fql_sim import motion
from fql_sim.config import WorldConfig
from fql_sim.maps import make_map, random_start
from fql_sim.sonar import FaultDraws, add_faults, contact_reading
from fql_sonar.actions import FORWARD
from fql_sonar.reward import sonar_reward, step_reward


class BatchedGridWorld:
    def __init__(self, config=None, seeds=(0,), maps=None):
        self.config = config or WorldConfig()
        self.rngs = [np.random.default_rng(s) for s in seeds]
        self.faults = FaultDraws(self.rngs)
        self.n = len(self.rngs)
        if maps is None:
            maps = [make_map(self.config, rng) for rng in self.rngs]
        if len(maps) != self.n:
            raise ValueError(f'need one map per world: {len(maps)} maps for {self.n} worlds')
        unique = {id(m): m for m in maps}
        index = {key: k for k, key in enumerate(unique)}
        self.maps = maps
        self.map_index = np.array([index[id(m)] for m in maps])
        shapes = {m.grid.shape for m in unique.values()}
        if len(shapes) != 1:
            raise ValueError(f'all maps must have one shape, got {sorted(shapes)}')
        (self.h, self.w), self.k = shapes.pop(), self.config.headings
        stack = list(unique.values())
        self.cells = np.zeros((self.n, 2), dtype=int)
        self.headings = np.zeros(self.n, dtype=int)
        self.steps = np.zeros(self.n, dtype=int)
        if self.config.continuous:
            self.stacked = np.concatenate([m.grid for m in stack])
            self.row0 = self.map_index * self.h
            self.xy = np.zeros((self.n, 2))
            self.theta = np.zeros(self.n)
            return
        # Flat tables indexed by ((map * K + heading) * H + i) * W + j.
        self.sonar = np.stack([m.sonar_m.transpose(0, 2, 3, 1) for m in stack]).reshape(-1, 3)
        self.blocked = np.stack([m.blocked for m in stack]).ravel()
        self.rewards = np.stack([m.sonar_rewards for m in stack]).ravel()
        self.moves = stack[0].moves

    def reset(self):
        for n in range(self.n):
            self._reset_one(n)
        return self._observe(slice(None))

    def _reset_one(self, n):
        free = self.maps[n].start_cells
        self.cells[n], self.headings[n] = random_start(self.rngs[n], free, self.k)
        self.steps[n] = 0
        if self.config.continuous:
            c = self.config.cell_m
            self.xy[n] = (self.cells[n, 1] + 0.5) * c, (self.cells[n, 0] + 0.5) * c
            self.theta[n] = np.radians(self.config.turn_deg) * self.headings[n]

    def _flat(self, idx):
        """Row in the flat tables of the worlds `idx` (a slice or an index array)."""
        cells = self.cells[idx]
        base = (self.map_index[idx] * self.k + self.headings[idx]) * self.h
        return (base + cells[:, 0]) * self.w + cells[:, 1]

    def _observe(self, idx, flat=None):
        if self.config.continuous:
            xy = self.xy[idx]
            obs = motion.sense(self.stacked, self.config, xy[:, 0], xy[:, 1], self.theta[idx],
                               self.row0[idx])
        else:
            obs = self.sonar[self._flat(idx) if flat is None else flat]
        if self.config.noisy:
            obs = add_faults(obs, self.config, self.faults.take(np.arange(self.n)[idx]))
        return obs

    def step(self, actions):
        """actions: (N,) ints. Returns obs (N, 3), reward (N,), terminated (N,),
        truncated (N,), info with final_obs (N, 3), collision (N,), and the cells (N, 2)
        and headings (N,) reached before any reset."""
        actions = np.asarray(actions)
        everyone = slice(None)
        cfg = self.config
        if cfg.continuous:
            collided = self._advance(actions)
            flat = None
        else:
            fwd = actions == FORWARD
            collided = fwd & self.blocked[self._flat(everyone)]
            move = fwd & ~collided
            self.cells[move] += self.moves[self.headings[move]]
            self.headings = (self.headings + _TURN[actions]) % self.k
            flat = self._flat(everyone)
        self.steps += 1
        final_obs = self._observe(everyone, flat)
        contact = self.maps[0].contact
        for n in collided.nonzero()[0]:
            final_obs[n, contact] = contact_reading(cfg, self.rngs[n])
        if cfg.noisy or cfg.continuous:
            sonar = sonar_reward(final_obs, cfg.min_range_m, cfg.max_range_m)
        else:
            sonar = self.rewards[flat]
        reward = step_reward(sonar, collided, actions != FORWARD, cfg.reward)
        truncated = ~collided & (self.steps >= cfg.steps_per_episode)
        info = {
            'final_obs': final_obs, 'collision': collided,
            'cells': self.cells.copy(), 'headings': self.headings.copy(),
        }
        if cfg.continuous:
            info.update(xy=self.xy.copy(), theta=self.theta.copy())
        done = (collided | truncated).nonzero()[0]
        obs = final_obs.copy()
        for n in done:
            self._reset_one(n)
        if len(done):
            obs[done] = self._observe(done)
        return obs, reward, collided, truncated, info

    def _advance(self, actions):
        forward, turn = motion.action_motion(self.config, actions)
        x, y, self.theta, collided = motion.advance(
            self.stacked, self.config, self.xy[:, 0], self.xy[:, 1], self.theta, forward, turn,
            self.row0)
        self.xy = np.stack([x, y], axis=1)
        self.cells = np.stack(motion.cell_of(self.config, x, y), axis=1)
        self.headings = motion.heading_index(self.config, self.theta)
        return collided


_TURN = np.array([0, 1, -1])  # heading change of forward, turn left, turn right
