"""The robot's world as built: the CR-6's footprint (fql_sim.body) among shapes
(fql_sim.shapes), its three sonars at their mounts hearing what physics lets them
(fql_sim.echoes), the gait's strides and turns. N worlds step at once by compiled
kernels (fql_sim.shape_kernels), with BatchedGridWorld's API in continuous motion: the
tools train and evaluate in either. ShapeWorld is one of them with the Gymnasium API.

A map of cells becomes shapes with `scene_from_grid`: its walls traced and straightened
(fql_sim.trace), so a slanted wall is one plane, and small blocks (chair and table legs)
as circles. With a sonar box, each episode draws its own sonar numbers from it (domain
randomisation, Tobin et al., IROS 2017), or runs at one corner of it (`at_corner`).
"""

import dataclasses
import functools
import math
import os
import types

import numba
import numpy as np

from cr6_driver.kinematics import default_calibration, load_calibration
from fql_sim.body import footprint
from fql_sim.echoes import EchoModel, shifted
from fql_sim.maps import make_map
from fql_sim.motion import action_motion, cell_of, heading_index
from fql_sim.rooms import regions
from fql_sim.shape_kernels import cones, echo_at, echo_row, pack, room, touches
from fql_sim.shapes import shapes
from fql_sim.sonar import FaultDraws, add_faults
from fql_sim.trace import wall_segments
from fql_sonar.actions import FORWARD_ID, LEFT_ID, RIGHT_ID
from fql_sonar.reward import sonar_reward, step_reward

START_TRIES = 1024
TRIES_AT_ONCE = 16
# The maps' cells: the families were drawn for a 10 cm disc in 10 cm cells (doorways of
# 60-90 cm, corridors of 50-100 cm). At 15 cm a cell, a 44 cm CR-6 walks doorways of
# 90-135 cm and corridors of 75-150 cm, as buildings have them, and turns in them.
SHAPE_CELL_M = 0.15
MAP_POOL = 64  # new_map_on_reset: the maps that episodes draw from
LEG_CELLS = 4  # a blocked region of at most this many cells is a leg: a circle
CHUNK = 64  # worlds a thread senses, or moves with one set of scratch arrays


@dataclasses.dataclass(frozen=True)
class Robot:
    """The CR-6 as built: its footprint (fql_sim.body) and its sonars' mounts (3, 3):
    x, y (m, body frame) and yaw (degrees), left, front, right."""

    footprint: object
    mounts: np.ndarray


def robot_as_built(calibration=None):
    """The Robot of a cr6_driver calibration file (the shipped one for None or '')."""
    cal = load_calibration(calibration or default_calibration())
    return Robot(footprint(cal), np.array(cal.sonar_mounts, dtype=float))


class BatchedShapeWorld:
    def __init__(self, config, seeds, robot, scenes, starts, scene_index=None, echo_model=None,
                 box=None):
        """config: a WorldConfig in continuous motion (stride, turn, noise, loss, range
        limits, odometry; cell_m, the size of the cells counted as visited); scenes: a
        list of fql_sim.shapes.Shapes, starts: for each, the (K, 2) points an episode may
        start from (one without room to turn round and take a stride is drawn again,
        `start_room_m`); scene_index: each world's scene (default: world n, scene n);
        echo_model: the nominal EchoModel; box: a sonar box ({name: (low, nominal, high,
        why)}, fql_sim.echoes.SONAR_BOX) to draw from each episode, or None for the
        nominal model throughout."""
        if not config.continuous:
            raise ValueError('the shape world walks the gait (motion continuous)')
        self.config, self.robot, self.box = config, robot, box
        self.echo_model = dataclasses.replace(echo_model or EchoModel(),
                                              max_range_m=config.max_range_m)
        self.n = len(seeds)
        self.rngs = [_world_rng(s) for s in seeds]
        self.faults = FaultDraws(self.rngs)  # each spawns its own: first the pings',
        self.box_rngs = [r.spawn(1)[0] for r in self.rngs]  # then the box's
        self.map_index = np.arange(self.n, dtype=np.int64) if scene_index is None else \
            np.asarray(scene_index, dtype=np.int64)
        if len(self.map_index) != self.n or not 0 <= self.map_index.min() <= \
                self.map_index.max() < len(scenes):
            raise ValueError(f'need a scene for each of {self.n} worlds')
        self.scenes, self.packed = scenes, pack(scenes)
        starts = [np.asarray(s, dtype=float).reshape(-1, 2) for s in starts]
        if min(len(s) for s in starts) == 0:
            raise ValueError('a scene has no start to begin from')
        counts = np.array([len(s) for s in starts], dtype=np.int64)
        self._starts = (np.concatenate(starts), np.cumsum(counts) - counts, counts)
        top = np.max([np.vstack([s.segments.reshape(-1, 2), s.circles[:, :2], (0, 0)]).max(0)
                      for s in scenes], axis=0)
        self.w, self.h = (np.floor(top / config.cell_m).astype(int) + 1).tolist()
        fp = robot.footprint
        self._body = (fp.body, fp.legs, fp.leg_radius, fp.reach_m)
        # Set down where it can turn round in place and then take a stride any way, as a
        # user puts a robot on the floor: a start nearer a wall than that (its feet a
        # millimetre off it) dies at its first move whatever the table does, and such
        # starts were most of the shape world's deaths.
        self.start_room_m = fp.reach_m + config.stride_m
        self.mounts = np.ascontiguousarray(robot.mounts, dtype=float)
        self.params = np.tile(echo_row(self.echo_model), (self.n, 1))
        self.dropout = np.full(self.n, config.dropout)
        self.contact_loss = np.full(self.n, config.contact_loss)
        self.corner = None
        self.new_maps = None
        self._forward, self._turn = action_motion(config, [FORWARD_ID, LEFT_ID, RIGHT_ID])
        self.xy, self.theta = np.zeros((self.n, 2)), np.zeros(self.n)
        self.steps = np.zeros(self.n, dtype=int)
        self.retired = np.zeros(self.n, dtype=bool)

    def retire(self, worlds):
        """These worlds (indices) step no more: their episodes are over for good (evaluate's
        one episode a seed), and stepping them was most of an evaluation's work. A retired
        world stands still, reads no echo (+inf) and neither ends nor restarts, until
        reset or restarted."""
        self.retired[worlds] = True

    def reseed(self, n, seed):
        """World n's generators anew from seed: its starts, its pings, its box draws."""
        self.rngs[n] = _world_rng(seed)
        self.faults.rngs[n] = self.rngs[n].spawn(1)[0]
        self.faults.cursor[n] = self.faults.BLOCK
        self.box_rngs[n] = self.rngs[n].spawn(1)[0]

    @property
    def cells(self):
        return np.stack(cell_of(self.config, self.xy[:, 0], self.xy[:, 1]), axis=1)

    @property
    def headings(self):
        return heading_index(self.config, self.theta)

    @property
    def reach_m(self):
        return self.robot.footprint.reach_m

    def episode_maps(self):
        """Each world's grid map this episode (shape_worlds: the maps its scenes came
        from)."""
        return [self.grid_maps[k] for k in self.map_index]

    def at_corner(self, corner):
        """Run every episode at this corner of the box ({name: value}), or world n at
        corner[n] (a list), from now on."""
        self.corner = [dict(corner)] * self.n if isinstance(corner, dict) else list(corner)
        if len(self.corner) != self.n:
            raise ValueError(f'need a corner for each of {self.n} worlds')
        self._set_sonar(np.arange(self.n), self.corner)

    def reset(self):
        self.restart(range(self.n))
        return self.observe(np.arange(self.n))

    def restart(self, worlds):
        """New episodes in these worlds from random clear starts, and new sonar draws
        (and new maps, where the world draws them: shape_worlds with new_map_on_reset)."""
        worlds = np.asarray(worlds, dtype=np.intp)
        if self.new_maps is not None and len(worlds):
            self.new_maps(worlds)
        if self.box is not None and self.corner is None and len(worlds):
            self._set_sonar(worlds, [self.draw(self.box_rngs[n]) for n in worlds])
        self._place(worlds)
        self.steps[worlds] = 0
        self.retired[worlds] = False

    def draw(self, rng):
        """One episode's sonar numbers, each uniform between the box's low and high."""
        return {name: float(rng.uniform(low, high)) for name, (low, _, high, _) in
                sorted(self.box.items())}

    def _set_sonar(self, worlds, values):
        for n, value in zip(worlds, values, strict=True):
            self.params[n] = echo_row(shifted(self.echo_model, value))
            self.dropout[n] = value.get('dropout', self.config.dropout)
            self.contact_loss[n] = value.get('contact_loss', self.config.contact_loss)

    def _place(self, worlds):
        """Each world at a random start (uniform over its scene's, heading uniform) with
        start_room_m to every shape, TRIES_AT_ONCE draws from its generator at a time."""
        left = np.asarray(worlds, dtype=np.intp)
        for _ in range(0, START_TRIES, TRIES_AT_ONCE):
            if not len(left):
                return
            draws = np.stack([self.rngs[n].random((TRIES_AT_ONCE, 2)) for n in left])
            placed = np.zeros(len(left), dtype=bool)
            place(self.packed, self.map_index, left, self._starts, draws, self.start_room_m,
                  self.xy, self.theta, placed)
            left = left[~placed]
        m = self.map_index[left[0]]
        raise ValueError(f'map {m}: no start of {START_TRIES} tried leaves the CR-6 '
                         f'{self.start_room_m:.2f} m to every shape, to turn round in place '
                         '(is the map drawn for its 44 cm?)')

    def observe(self, worlds):
        """What the sonars of these worlds (indices) hear now, faults and all."""
        raw = np.empty((len(worlds), 3))
        sense(self.packed, self.map_index, self.xy, self.theta, self.mounts, self.params,
              worlds, raw)
        return self.with_faults(raw, worlds)

    def with_faults(self, raw, worlds):
        """Echo ranges (len(worlds), 3) as these worlds' pings report them: noise, loss."""
        return add_faults(raw, self.config, self.faults.take(worlds), self.dropout[worlds])

    def starts_of(self, scene):
        """The (K, 2) points an episode in this scene (index) may start from."""
        points, first, count = self._starts
        return points[first[scene]:first[scene] + count[scene]]

    def step(self, actions, restart=True):
        """As BatchedGridWorld.step in continuous motion (restart=False: ended episodes
        are left as they ended). A contact is any part of the footprint touching a shape,
        after a stride or a turn (a leg swings in)."""
        actions = np.asarray(actions, dtype=np.intp)
        if actions.min() < 0 or actions.max() > 2:
            raise ValueError(f'actions must be 0, 1 or 2 (forward, left, right): {actions}')
        forward, turn = self._forward[actions], self._turn[actions]
        live = (~self.retired).nonzero()[0]
        collided = np.zeros(self.n, dtype=bool)
        move(self.packed, self.map_index, self.xy, self.theta, forward, turn, self._body,
             live, collided)
        self.steps[live] += 1
        final_obs = np.full((self.n, 3), np.inf)
        final_obs[live] = self.observe(live)
        hit = collided.nonzero()[0]
        lost = np.array([self.rngs[n].random() < self.contact_loss[n] for n in hit], bool)
        final_obs[hit, 1] = np.where(lost, np.inf, 0.0)  # the front sonar at contact
        cfg = self.config
        sonar = sonar_reward(final_obs, cfg.min_range_m, cfg.max_range_m)
        reward = step_reward(sonar, collided, forward == 0, cfg.reward)
        truncated = ~collided & ~self.retired & (self.steps >= cfg.steps_per_episode)
        info = {'final_obs': final_obs, 'collision': collided, 'cells': self.cells,
                'headings': self.headings, 'xy': self.xy.copy(), 'theta': self.theta.copy()}
        done = (collided | truncated).nonzero()[0] if restart else np.zeros(0, dtype=np.intp)
        obs = final_obs.copy()
        self.restart(done)
        if len(done):
            obs[done] = self.observe(done)
        return obs, reward, collided, truncated, info


def scene_from_grid(grid, cell_m, soft=None, tolerance=1.0):
    """Shapes of a 0/1 grid (row 0 at y = 0): walls traced around the free space and
    straightened within tolerance cells (fql_sim.trace; 0: exactly the cells' faces), and
    each blocked region of at most LEG_CELLS cells as a circle of its area. soft: the
    blocked cells of fabric; a wall is soft where the cell behind its middle is."""
    grid = np.asarray(grid)
    labels = regions(1 - grid)  # the blocked regions, labelled
    counts = np.bincount(labels.ravel())
    leg = counts <= LEG_CELLS
    leg[0] = False  # the free space
    solid = grid.astype(bool) & ~leg[labels]
    ii, jj = np.indices(grid.shape)
    # Sums of whole cell indices are exact, so these are the legs' cells' means.
    middle = [np.bincount(labels.ravel(), weights=a.ravel())[leg] / counts[leg] for a in (jj, ii)]
    circles = np.column_stack([(middle[0] + 0.5) * cell_m, (middle[1] + 0.5) * cell_m,
                               np.sqrt(counts[leg] / math.pi) * cell_m])
    segments = wall_segments(solid, cell_m, tolerance=tolerance)
    scene = shapes(segments=segments, circles=circles)
    if soft is None or not soft.any():
        return scene
    return dataclasses.replace(scene, soft_segments=_behind(segments, soft & solid, cell_m))


def _behind(segments, cells, cell_m):
    """(S,): whether the cell behind each segment's middle, on either side, is in cells
    (a free cell never is)."""
    segments = np.asarray(segments, dtype=float).reshape(-1, 4)
    middle = (segments[:, :2] + segments[:, 2:]) / 2
    e = segments[:, 2:] - segments[:, :2]
    normal = np.column_stack([-e[:, 1], e[:, 0]]) / np.hypot(e[:, 0], e[:, 1])[:, None]
    h, w = cells.shape
    found = np.zeros(len(segments), dtype=bool)
    for side in (-0.5, 0.5):
        j, i = np.floor((middle + side * cell_m * normal) / cell_m).astype(int).T
        inside = (i >= 0) & (i < h) & (j >= 0) & (j < w)
        found[inside] |= cells[i[inside], j[inside]]
    return found


def _world_rng(seed):
    """Not the seed's own stream: that one may have drawn the world's map."""
    return np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])


def shape_worlds(config, seeds, robot, maps=None, **kwargs):
    """A BatchedShapeWorld on grid maps (each world its own of config's family, drawn
    from its seed, or maps[n]), turned into shapes (scene_from_grid)."""
    if config.new_map_on_reset and maps is not None:
        raise ValueError('new_map_on_reset draws every map from the worlds\' seeds; give no '
                         'maps')
    if maps is None:  # a seed's map once: worlds that share a seed share it (corners)
        drawn = {s: make_map(config, np.random.default_rng(s)) for s in dict.fromkeys(seeds)}
        maps = [drawn[s] for s in seeds]
    if len(maps) != len(seeds):
        raise ValueError(f'need one map per world: {len(maps)} maps for {len(seeds)} worlds')
    pool = []
    if config.new_map_on_reset:  # the pool episodes draw their maps from, past the worlds'
        rng = np.random.default_rng(np.random.SeedSequence(seeds[0]).spawn(2)[1])
        pool = [make_map(config, rng) for _ in range(max(MAP_POOL - len(maps), 0))]
    unique = {id(m): m for m in maps + pool}
    order = {key: k for k, key in enumerate(unique)}
    c = config.cell_m
    scenes = [scene_from_grid(m.grid, c, m.soft, 0.0 if m.on_axes else 1.0)
              for m in unique.values()]
    world = BatchedShapeWorld(
        config, seeds, robot, scenes,
        [(np.asarray(m.start_cells)[:, ::-1] + 0.5) * c for m in unique.values()],
        [order[id(m)] for m in maps], **kwargs)
    world.maps = maps
    world.grid_maps = list(unique.values())
    world.h = max(m.grid.shape[0] for m in maps)
    world.w = max(m.grid.shape[1] for m in maps)
    if config.new_map_on_reset:
        world.new_maps = functools.partial(_another_map, world)
    return world


def _another_map(world, worlds):
    """Each world's next map: one of the pool's, at random (new_map_on_reset). Tracing a
    map costs 30 ms, a training run's whole step budget for several steps."""
    for n in worlds:
        world.map_index[n] = world.rngs[n].integers(len(world.scenes))


def _sense(pk, map_index, xy, theta, mounts, params, worlds, out):
    """The three sonars' ranges (len(worlds), 3) of these worlds, no faults. A thread
    takes CHUNK worlds at a time to sense_rows: the same kernel as a lone world's, where
    the loop's body compiled inside the parallel loop ran a quarter slower."""
    for chunk in numba.prange((worlds.shape[0] + CHUNK - 1) // CHUNK):
        sense_rows(pk, map_index, xy, theta, mounts, params, worlds, out, chunk * CHUNK,
                   min((chunk + 1) * CHUNK, worlds.shape[0]))


@numba.njit(cache=True, nogil=True)
def sense_rows(pk, map_index, xy, theta, mounts, params, worlds, out, first, end):
    """_sense for rows first to end of worlds."""
    for row in range(first, end):
        n = worlds[row]
        x, y, h = xy[n, 0], xy[n, 1], theta[n]
        c, s = math.cos(h), math.sin(h)
        cone = cones(params[n])
        for k in range(3):
            mx, my = mounts[k, 0], mounts[k, 1]
            out[row, k] = echo_at(pk, map_index[n], x + c * mx - s * my, y + s * mx + c * my,
                                  h + math.radians(mounts[k, 2]), params[n], cone)


@numba.njit(cache=True, nogil=True)
def place(pk, map_index, worlds, starts, draws, clear_m, xy, theta, placed):
    """Each world of worlds at the first of its draws (tries, 2: the start, the heading,
    uniform in [0, 1)) whose start is clear_m from every shape; placed says which were."""
    points, first, count = starts
    for row in range(worlds.shape[0]):
        n = worlds[row]
        m = map_index[n]
        for t in range(draws.shape[1]):
            k = first[m] + min(int(draws[row, t, 0] * count[m]), count[m] - 1)
            x, y, h = points[k, 0], points[k, 1], draws[row, t, 1] * 2 * math.pi
            if room(pk, m, x, y) >= clear_m:
                xy[n, 0], xy[n, 1], theta[n], placed[row] = x, y, h, True
                break


def _move(pk, map_index, xy, theta, forward, turn, body, worlds, collided):
    """Turn, then stride, each of these worlds in place; a pose that would touch is not
    taken. The footprint's scratch arrays are a chunk's of worlds, not a world's."""
    shape, legs, leg_radius, reach = body
    chunks = (worlds.shape[0] + CHUNK - 1) // CHUNK
    for chunk in numba.prange(chunks):
        scratch = (np.empty_like(shape), np.empty_like(legs), np.empty((shape.shape[0], 4)))
        for row in range(chunk * CHUNK, min((chunk + 1) * CHUNK, worlds.shape[0])):
            n = worlds[row]
            h = (theta[n] + turn[n]) % (2 * math.pi)
            x, y = xy[n, 0] + forward[n] * math.cos(h), xy[n, 1] + forward[n] * math.sin(h)
            if touches(pk, map_index[n], x, y, h, shape, legs, leg_radius, reach, scratch):
                collided[n] = True
            else:
                xy[n, 0], xy[n, 1], theta[n] = x, y, h


class ShapeWorld:
    """One shape world with GridWorld's API: `reset(*, seed=None, options=None) -> (obs,
    info)`, `step(action) -> (obs, reward, terminated, truncated, info)`; obs the (left,
    front, right) ranges in metres, +inf for no echo; `pose()` (x, y, heading). A new map
    each episode is config.new_map_on_reset's (options are not read)."""

    def __init__(self, config, robot, scene=None, starts=None, seed=None, **kwargs):
        """On the scene, from the starts; with no scene, on config's maps (shape_worlds)."""
        self.batch = shape_worlds(config, [seed], robot, **kwargs) if scene is None else \
            BatchedShapeWorld(config, [seed], robot, [scene], [starts], **kwargs)
        self.config = config

    def pose(self):
        """(x, y, heading) in metres and radians, as GridWorld.pose."""
        return np.array([*self.batch.xy[0], self.batch.theta[0]])

    def place(self, pose):
        self.batch.xy[0], self.batch.theta[0] = pose[:2], pose[2]

    @property
    def cell(self):
        return tuple(int(v) for v in self.batch.cells[0])

    @property
    def map(self):
        """The grid map the current scene was traced from (the sim's map topic)."""
        return self.batch.grid_maps[self.batch.map_index[0]]

    @property
    def grid(self):
        return self.map.grid

    def move(self, forward_m, turn_rad):
        """A turn then a stride of any size (the emulator's gait), as GridWorld.move:
        (obs, collided); no reward, no step count."""
        b = self.batch
        collided = np.zeros(1, dtype=bool)
        move(b.packed, b.map_index, b.xy, b.theta, np.array([float(forward_m)]),
             np.array([float(turn_rad)]), b._body, np.zeros(1, dtype=np.intp), collided)
        return self.observe(), bool(collided[0])

    @property
    def steps(self):
        return int(self.batch.steps[0])

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self.batch.reseed(0, seed)
        self.batch.restart([0])
        return self.observe(), {'collision': False, 'cell': self.cell}

    def observe(self):
        return self.batch.observe(np.zeros(1, dtype=np.intp))[0]

    def step(self, action):
        """As BatchedShapeWorld.step, but the episode is not restarted when it ends."""
        obs, reward, terminated, truncated, info = self.batch.step(np.array([action]),
                                                                    restart=False)
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), {
            'collision': bool(info['collision'][0]), 'cell': self.cell}


def _kernel(f, parallel):
    """f compiled, under a name of its own: numba's cache keys a kernel by its name and
    code, not by its options, so f's serial and parallel kernels would share one entry,
    and a process that found it would run the first compiled for both."""
    name = f'{f.__name__}_parallel' if parallel else f.__name__
    g = types.FunctionType(f.__code__, f.__globals__, name)
    g.__qualname__ = name
    return numba.njit(cache=True, nogil=True, parallel=parallel)(g)


# Each kernel twice: threads pay for a batch, and cost a lone world (the sim node's) a
# millisecond a call to wake, more with the learner busy beside it.
PARALLEL_FROM = 64  # worlds
# Between two kernel calls a step's Python runs for a millisecond, and OpenMP's threads
# spin through it by default (300000 turns): beside two busy processes they took 1.6-1.8
# times the CPU of one thread for less work. 2000 turns let them sleep; read by libgomp
# when numba first loads it, so a user's own setting wins (docs/speed.md).
os.environ.setdefault('GOMP_SPINCOUNT', '2000')
_SERIAL = {f: _kernel(f, False) for f in (_sense, _move)}
_PARALLEL = {f: _kernel(f, True) for f in (_sense, _move)}


def sense(pk, map_index, xy, theta, mounts, params, worlds, out):
    kernels = _PARALLEL if len(worlds) >= PARALLEL_FROM else _SERIAL
    kernels[_sense](pk, map_index, xy, theta, mounts, params, worlds, out)


def move(pk, map_index, xy, theta, forward, turn, body, worlds, collided):
    kernels = _PARALLEL if len(worlds) >= PARALLEL_FROM else _SERIAL
    kernels[_move](pk, map_index, xy, theta, forward, turn, body, worlds, collided)
