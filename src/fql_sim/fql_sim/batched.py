"""N independent grid worlds stepped at once with numpy, for the experiments.

Both motion modes: grid (flat tables, filled as the robots reach new cells) and
continuous (the maps stacked in one grid, every world's rays cast in one call).

World n behaves exactly like `GridWorld(config, seed=seeds[n])` (or with
`world_map=maps[n]`) that is reset whenever its episode ends: the batched world
resets it in the same step (Gymnasium's same-step autoreset). `step` returns the
observations to act on next; `info['final_obs']` holds those that ended episodes.
"""

import numba
import numpy as np

from fql_sim import motion, pcg64
from fql_sim.config import WorldConfig
from fql_sim.maps import make_map
from fql_sim.sonar import FaultDraws, add_faults, contact_reading
from fql_sim.tables import cell_tables, geometry
from fql_sonar.actions import FORWARD_ID, LEFT_ID, RIGHT_ID
from fql_sonar.reward import sonar_reward, step_reward


class BatchedGridWorld:
    def __init__(self, config=None, seeds=(0,), maps=None):
        self.config = config or WorldConfig()
        self.rngs = [np.random.default_rng(s) for s in seeds]
        self.faults = FaultDraws(self.rngs) if self.config.noisy else None  # 14-23 us a world
        self.n = len(self.rngs)
        if maps is not None and self.config.new_map_on_reset:
            raise ValueError('new_map_on_reset draws every map from the worlds\' seeds; '
                             'give no maps')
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
        # Every map's start cells, and where each world's generator keeps its state, for
        # the compiled restarts: the kernels write there, so self.rngs are never replaced.
        self._index_starts(stack)
        self.addresses = np.array([pcg64.state_address(r) for r in self.rngs], dtype=np.intp)
        self.cells = np.zeros((self.n, 2), dtype=int)
        self.headings = np.zeros(self.n, dtype=int)
        self.steps = np.zeros(self.n, dtype=int)
        self.stacked = np.concatenate([m.grid for m in stack])
        self.row0 = self.map_index * self.h
        if self.config.continuous:
            self.xy = np.zeros((self.n, 2))
            self.theta = np.zeros(self.n)
            return
        # What each pose reads, at rows slot * K + heading of flat tables: a cell (all its
        # headings) gets a slot when a robot first stands on it, so new maps cost what
        # their robots visit. Maps whose tables are built already lend them.
        self.slot = np.full((len(stack), self.h, self.w), -1)
        self.sonar, self.blocked, self.rewards = np.empty((0, 3)), np.empty(0, bool), np.empty(0)
        self.used = 0
        self.free = np.empty(0, dtype=int)  # slots of cells on maps that were replaced
        for k, m in enumerate(stack):
            if 'tables' in m.__dict__:
                cells = self.h * self.w
                per_cell = (np.moveaxis(x, 0, 2).reshape((cells,) + x.shape[:1] + x.shape[3:])
                            for x in m.tables)  # (K, H, W, ...) -> (H * W, K, ...)
                self._store(np.full(cells, k), *np.divmod(np.arange(cells), self.w), *per_cell)
        self.moves = geometry(self.config).moves

    def _index_starts(self, stack):
        counts = [len(m.start_cells) for m in stack]
        if min(counts) == 0:
            raise ValueError('a map has no free cell to start from')
        self.starts = np.concatenate([m.start_cells for m in stack]).astype(np.int64)
        self.start_count = np.array(counts, dtype=np.int64)
        self.start_first = np.cumsum(self.start_count) - self.start_count

    def reset(self):
        self.restart(range(self.n))
        return self._observe(slice(None))

    def restart(self, worlds):
        """New episodes in these worlds (indices), from random starts (no observation):
        each world's start is `maps.random_start`'s, from its own generator, after its
        new map if new_map_on_reset (as GridWorld.reset draws them)."""
        worlds = np.asarray(worlds, dtype=np.intp)
        if self.config.new_map_on_reset and len(worlds):
            self._new_maps(worlds)
        restart_worlds(worlds, self.addresses, self.starts, self.start_first, self.start_count,
                       self.map_index, self.k, self.cells, self.headings, self.steps)
        if self.config.continuous:
            c = self.config.cell_m
            self.xy[worlds, 0] = (self.cells[worlds, 1] + 0.5) * c
            self.xy[worlds, 1] = (self.cells[worlds, 0] + 0.5) * c
            self.theta[worlds] = np.radians(self.config.turn_deg) * self.headings[worlds]

    def _new_maps(self, worlds):
        """World n owns map n (no maps were given): its grid rows and its start cells are
        replaced, and its cells' table slots freed for the new map's cells."""
        for n in worlds:
            self.maps[n] = make_map(self.config, self.rngs[n])
            self.stacked[self.row0[n]:self.row0[n] + self.h] = self.maps[n].grid
            if not self.config.continuous:
                self.free = np.concatenate([self.free, self.slot[n][self.slot[n] >= 0]])
                self.slot[n] = -1
        self._index_starts(self.maps)

    def episode_maps(self):
        """Each world's WorldMap this episode."""
        return list(self.maps)

    @property
    def reach_m(self):
        """How far from the centre the robot reaches: its disc."""
        return self.config.body_radius_m

    def rows(self, idx):
        """Rows in the flat tables of the worlds `idx` (a slice or an index array), their
        cells' tables built if they were not."""
        cells, maps = self.cells[idx], self.map_index[idx]
        slots = self.slot[maps, cells[:, 0], cells[:, 1]]
        new = slots < 0
        if new.any():
            key = np.unique((maps[new] * self.h + cells[new, 0]) * self.w + cells[new, 1])
            self._build(*np.unravel_index(key, self.slot.shape))
            slots = self.slot[maps, cells[:, 0], cells[:, 1]]
        return slots * self.k + self.headings[idx]

    def build_all(self):
        """Every cell's tables now, not as robots reach them (learning reaches most)."""
        self._build(*np.nonzero(self.slot < 0))

    def _build(self, maps, i, j):
        self._store(maps, i, j, *cell_tables(self.stacked, self.config, i, j, maps * self.h))

    def _store(self, maps, i, j, sonar, blocked, rewards):
        """Slots for cells (maps, i, j), freed ones first, and their tables, each
        (n, K, ...)."""
        reused, self.free = self.free[:len(maps)], self.free[len(maps):]
        end = self.used + len(maps) - len(reused)
        if end * self.k > len(self.rewards):  # grow by doubling: amortised O(1) a cell
            size = 2 * end * self.k
            self.sonar, self.blocked, self.rewards = (
                grown(x, size) for x in (self.sonar, self.blocked, self.rewards))
        slots = np.concatenate([reused, np.arange(self.used, end)])
        rows = (slice(self.used * self.k, end * self.k) if not len(reused) else
                (slots[:, None] * self.k + np.arange(self.k)).ravel())
        self.sonar[rows] = sonar.reshape(-1, 3)
        self.blocked[rows], self.rewards[rows] = blocked.ravel(), rewards.ravel()
        self.slot[maps, i, j] = slots
        self.used = end

    def _observe(self, idx, flat=None):
        if self.config.continuous:
            xy = self.xy[idx]
            obs = motion.sense(self.stacked, self.config, xy[:, 0], xy[:, 1], self.theta[idx],
                               self.row0[idx])
        else:
            flat = self.rows(idx) if flat is None else flat  # before the tables: it may grow them
            obs = self.sonar[flat]
        if self.config.noisy:
            obs = add_faults(obs, self.config, self.faults.take(np.arange(self.n)[idx]))
        return obs

    def step(self, actions):
        """actions: (N,) ints. Returns obs (N, 3), reward (N,), terminated (N,),
        truncated (N,), info with final_obs (N, 3), collision (N,), and the cells (N, 2)
        and headings (N,) reached before any reset."""
        actions = np.ascontiguousarray(actions, dtype=np.int64)
        everyone = slice(None)
        cfg = self.config
        if cfg.continuous:
            collided = self._advance(actions)
            flat = None
        else:
            collided = np.empty(self.n, dtype=bool)
            if not grid_move(actions, self.rows(everyone), self.blocked, self.moves, self.k,
                             self.cells, self.headings, collided):
                raise ValueError(f'actions must be 0, 1 or 2 (forward, left, right): {actions}')
            flat = self.rows(everyone)
        self.steps += 1
        final_obs = self._observe(everyone, flat)
        contact = self.maps[0].contact
        for n in collided.nonzero()[0]:
            final_obs[n, contact] = contact_reading(cfg, self.rngs[n])
        if cfg.noisy or cfg.continuous:
            sonar = sonar_reward(final_obs, cfg.min_range_m, cfg.max_range_m)
        else:
            sonar = self.rewards[flat]
        reward = step_reward(sonar, collided, actions != FORWARD_ID, cfg.reward)
        truncated = ~collided & (self.steps >= cfg.steps_per_episode)
        info = {
            'final_obs': final_obs, 'collision': collided,
            'cells': self.cells.copy(), 'headings': self.headings.copy(),
        }
        if cfg.continuous:
            info.update(xy=self.xy.copy(), theta=self.theta.copy())
        done = (collided | truncated).nonzero()[0]
        obs = final_obs.copy()
        self.restart(done)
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


def grown(array, size):
    """array with room for size rows, the new ones unwritten: a new page costs this
    machine 30-50 us the first time it is touched, so only the old rows are copied."""
    out = np.empty((size,) + array.shape[1:], dtype=array.dtype)
    out[:len(array)] = array
    return out


@numba.njit(cache=True, nogil=True, inline='always')
def restart_one(n, addresses, starts, start_first, start_count, map_index, k, cells,
                headings, steps):
    """World n's random start, as `random_start` draws it from the world's generator."""
    m = map_index[n]
    cell = start_first[m] + np.int64(pcg64.next_double(addresses[n]) * start_count[m])
    cells[n, 0], cells[n, 1] = starts[cell, 0], starts[cell, 1]
    headings[n] = np.int64(pcg64.next_double(addresses[n]) * k)
    steps[n] = 0


@numba.njit(cache=True, nogil=True)
def restart_worlds(worlds, addresses, starts, start_first, start_count, map_index, k, cells,
                   headings, steps):
    for n in worlds:
        restart_one(n, addresses, starts, start_first, start_count, map_index, k, cells,
                    headings, steps)


@numba.njit(cache=True, nogil=True)
def grid_move(actions, rows, blocked, moves, headings_count, cells, headings, collided):
    """Grid motion of N robots, in place: forward moves a robot one `moves` step unless
    its pose (table row `rows`) is blocked, where it stays and collides; turns rotate it.
    False, and nobody moved, if an action is none of the three."""
    for n in range(actions.shape[0]):
        if actions[n] not in (FORWARD_ID, LEFT_ID, RIGHT_ID):
            return False
    for n in range(actions.shape[0]):
        a, h = actions[n], headings[n]
        collided[n] = a == FORWARD_ID and blocked[rows[n]]
        if a == FORWARD_ID:
            if not collided[n]:
                cells[n, 0] += moves[h, 0]
                cells[n, 1] += moves[h, 1]
        elif a == LEFT_ID:
            headings[n] = (h + 1) % headings_count
        else:
            headings[n] = (h - 1) % headings_count
    return True
