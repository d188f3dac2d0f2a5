import math
import os
import subprocess
import sys

import numpy as np
import pytest

from cr6_driver.kinematics import default_calibration, load_calibration
from fql_sim.config import make_world
from fql_sim.scene import clearance
from fql_sim.shape_world import ShapeWorld, robot_as_built, scene_from_grid, shape_worlds
from fql_sim.shapes import CIRCLE, cast, shapes
from fql_sonar.actions import FORWARD, TURN_LEFT

EXACT = make_world('hc_sr04', 'continuous', noise_m=0.0, dropout=0.0, crosstalk=0.0,
                   quantum_m=0.0)


@pytest.fixture(scope='module')
def cal():
    return load_calibration(default_calibration())


@pytest.fixture(scope='module')
def robot():
    return robot_as_built()


def test_a_grid_becomes_its_walls_and_a_lone_block_a_circle():
    grid = np.zeros((20, 20), dtype=np.uint8)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = 1
    grid[10, 5] = 1  # a chair leg
    scene = scene_from_grid(grid, 0.1)
    assert np.allclose(sorted(scene.segments.tolist()), [
        [0.1, 0.1, 1.9, 0.1], [0.1, 1.9, 0.1, 0.1], [1.9, 0.1, 1.9, 1.9], [1.9, 1.9, 0.1, 1.9]])
    assert scene.circles.tolist() == [[0.55, 1.05, pytest.approx(0.1 / math.sqrt(math.pi))]]
    assert cast(scene, 0.3, 1.05, 0.0)[2][0] == CIRCLE


def test_the_front_sonar_reads_from_its_mount_and_the_feet_touch_first(cal, robot):
    wall = shapes(segments=[(1.0, -2.0, 1.0, 2.0)])
    world = ShapeWorld(EXACT, robot, wall, [(0.5, 0.0)], seed=1)
    world.reset()
    world.place([0.5, 0.0, 0.0])
    front_mount = cal.sonar_mounts[1][0]
    assert world.observe()[1] == pytest.approx(1.0 - 0.5 - front_mount)
    collided = False
    while not collided:
        _, reward, collided, _, _ = world.step(FORWARD)
    # Stopped by the front feet (0.165 m ahead, 1 cm thick), not by a point at the centre.
    assert 1.0 - 0.175 - 0.04 <= world.pose()[0] <= 1.0 - 0.175
    assert reward == EXACT.reward.collision_penalty


def test_a_turn_that_swings_a_leg_into_a_pillar_collides(robot):
    # A pillar just clear of the left front foot, 15 degrees round towards the middle one.
    foot = np.array([0.08 + 0.12 * math.cos(math.radians(45)), 0.06 + 0.12 * math.sin(
        math.radians(45))])
    at = np.array([[math.cos(0.35), -math.sin(0.35)], [math.sin(0.35), math.cos(0.35)]]) @ foot
    pillar = shapes(circles=[(*at, 0.015)], segments=[(5.0, -1.0, 5.0, 1.0)])
    world = ShapeWorld(EXACT, robot, pillar, [(2.0, 0.0)], seed=2)
    world.reset()
    world.place([0.0, 0.0, 0.0])  # nearer than a start may be
    hit = [world.step(TURN_LEFT)[2] for _ in range(2)]
    assert hit == [False, True] or hit == [True, True]


def test_every_start_leaves_room_to_turn_round_and_take_a_stride(robot):
    # Starts are drawn from cell centres: some of a corridor's lie a few cm off a wall.
    config = make_world('hc_sr04', 'continuous', map_family='corridors', cell_m=0.15)
    world = shape_worlds(config, list(range(40)), robot)
    room = robot.footprint.reach_m + config.stride_m
    for _ in range(5):
        world.reset()
        for n in range(world.n):
            assert clearance(world.scenes[world.map_index[n]], world.xy[n])[0] >= room
    near = [n for n in range(world.n) if (clearance(
        world.scenes[world.map_index[n]], world.starts_of(world.map_index[n])) < room).any()]
    assert near  # what the rule turns away


def test_a_map_without_room_to_turn_round_is_refused_by_the_room_it_needs(robot):
    narrow = shapes(segments=[(0.0, -0.2, 3.0, -0.2), (0.0, 0.2, 3.0, 0.2)])
    with pytest.raises(ValueError, match=r'0\.27 m to every shape, to turn round'):
        ShapeWorld(EXACT, robot, narrow, [(1.5, 0.0)], seed=1).reset()


def test_a_retired_world_stands_still_and_the_others_step_as_they_would(robot):
    config = make_world('hc_sr04', 'continuous', map_family='rooms', cell_m=0.15)
    twin, world = (shape_worlds(config, [3, 4], robot) for _ in range(2))
    twin.reset(), world.reset()
    world.retire([0])
    pose = world.xy[0].copy(), world.theta[0]
    for _ in range(30):
        seen, *_ = twin.step([FORWARD, TURN_LEFT])
        obs, _, ended, truncated, _ = world.step([FORWARD, TURN_LEFT])
        assert np.array_equal(obs[1], seen[1]) and np.isinf(obs[0]).all()
        assert not ended[0] and not truncated[0]
    assert np.array_equal(world.xy[0], pose[0]) and world.theta[0] == pose[1]
    assert world.steps[0] == 0 and world.steps[1] == 30
    world.reset()
    world.step([FORWARD, FORWARD])
    assert world.steps[0] == 1  # a reset brings it back


def test_an_episode_is_seeded_and_ends_at_its_step_limit(robot):
    grid = np.zeros((30, 30), dtype=np.uint8)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = 1
    scene = scene_from_grid(grid, 0.1)
    config = make_world('hc_sr04', 'continuous', steps_per_episode=5)

    def run(seed):
        world = ShapeWorld(config, robot, scene, [(1.5, 1.5)], seed)
        obs, _ = world.reset()
        out = [obs]
        for _ in range(5):
            obs, _, terminated, truncated, _ = world.step(TURN_LEFT)
            out.append(obs)
        return np.array(out), terminated, truncated

    a, terminated, truncated = run(3)
    assert np.array_equal(a, run(3)[0]) and not np.array_equal(a, run(4)[0])
    assert (terminated, truncated) == (False, True)


def test_a_sofas_cells_make_its_traced_walls_soft_and_the_rooms_stay_hard():
    grid = np.zeros((12, 12), dtype=np.uint8)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = 1
    grid[4:7, 3:9] = 1  # a 60 x 30 cm block
    soft = np.zeros_like(grid, dtype=bool)
    soft[4:7, 3:9] = True
    scene = scene_from_grid(grid, 0.1, soft)
    block = [np.all((seg[[0, 2]] >= 0.3 - 1e-9) & (seg[[0, 2]] <= 0.9 + 1e-9) &
                    (seg[[1, 3]] >= 0.4 - 1e-9) & (seg[[1, 3]] <= 0.7 + 1e-9))
             for seg in scene.segments]
    assert sum(block) == 4
    assert scene.soft_segments.tolist() == block
    assert scene_from_grid(grid, 0.1).soft_segments.sum() == 0


def test_the_furniture_familys_sofa_is_soft_and_its_draws_are_unchanged():
    from fql_sim.rooms import indoor_map, indoor_room

    for seed in range(5):
        grid, soft, _ = indoor_room('furniture', np.random.default_rng(seed))
        assert np.array_equal(grid, indoor_map('furniture', np.random.default_rng(seed)))
        assert soft.any() and (grid[soft] == 1).all()
        _, none, _ = indoor_room('rooms', np.random.default_rng(seed))
        assert not none.any()


@pytest.mark.parametrize('family', ['rooms', 'furniture', 'corridors', 'indoor'])
def test_a_family_that_draws_its_walls_on_the_axes_is_traced_on_them(family):
    from fql_sim.maps import make_map

    config = make_world('hc_sr04', 'continuous', map_family=family)
    tilted = []
    for seed in range(12):
        m = make_map(config, np.random.default_rng(seed))
        if not m.on_axes:
            continue  # indoor's slanted maps
        world = shape_worlds(config, [seed], robot_as_built(), maps=[m])
        x0, y0, x1, y1 = world.scenes[0].segments.T
        tilted.append(((np.abs(x1 - x0) > 1e-12) & (np.abs(y1 - y0) > 1e-12)).sum())
    assert len(tilted) >= 8 and sum(tilted) == 0, tilted


def test_the_slanted_familys_walls_are_straightened_into_slanted_planes():
    config = make_world('hc_sr04', 'continuous', map_family='slanted')
    for seed in range(5):
        x0, y0, x1, y1 = shape_worlds(config, [seed], robot_as_built()).scenes[0].segments.T
        off = np.degrees(np.arctan2(y1 - y0, x1 - x0)) % 90
        slanted = np.minimum(off, 90 - off) > 5
        assert (np.hypot(x1 - x0, y1 - y0)[slanted] > 1.0).any()  # not a staircase


def test_a_batch_hears_and_moves_as_each_of_its_worlds_alone():
    """The batch kernels hand a thread CHUNK worlds at a time: every world of a batch
    (any order, the last chunk part full) reads and moves as its lone kernel has it."""
    from fql_sim.shape_world import CHUNK, PARALLEL_FROM, move, sense

    config = make_world('hc_sr04', 'continuous', map_family='indoor')
    world = shape_worlds(config, list(range(100)), robot_as_built())
    world.reset()
    worlds = np.random.default_rng(0).permutation(np.tile(np.arange(100), 2))[:2 * CHUNK + 9]
    assert len(worlds) >= PARALLEL_FROM and len(worlds) % CHUNK
    args = world.packed, world.map_index, world.xy, world.theta, world.mounts, world.params
    batch = np.empty((len(worlds), 3))
    sense(*args, worlds, batch)
    alone = np.empty((1, 3))
    for row, n in enumerate(worlds):
        sense(*args, np.array([n]), alone)
        assert np.array_equal(alone[0], batch[row])
    assert np.isfinite(batch).any() and np.isinf(batch).any()
    forward, turn = np.full(100, 0.3), np.full(100, 0.2)  # strides long enough to touch
    unique = np.unique(worlds)[::-1]
    assert len(unique) >= PARALLEL_FROM and len(unique) % CHUNK
    batch_pose, batch_hit = (world.xy.copy(), world.theta.copy()), np.zeros(100, bool)
    move(world.packed, world.map_index, *batch_pose, forward, turn, world._body, unique,
         batch_hit)
    for n in unique:
        pose, hit = (world.xy.copy(), world.theta.copy()), np.zeros(100, bool)
        move(world.packed, world.map_index, *pose, forward, turn, world._body, np.array([n]),
             hit)
        assert hit[n] == batch_hit[n] and (pose[0][n] == batch_pose[0][n]).all() and \
            pose[1][n] == batch_pose[1][n]
    assert 0 < batch_hit.sum() < len(unique)


_KERNELS = '''
import sys
import numba
from fql_sim.config import make_world
from fql_sim.shape_world import robot_as_built, shape_worlds
for worlds in sys.argv[1:]:  # worlds of this many, in this order, each heard once
    shape_worlds(make_world('hc_sr04', 'continuous'), list(range(int(worlds))),
                 robot_as_built()).reset()
try:
    print(numba.threading_layer())
except ValueError:  # no parallel kernel ran
    print('none')
'''


def test_the_parallel_kernels_run_on_threads_when_loaded_from_the_cache(tmp_path):
    """The serial and the parallel kernel of one function once shared numba's cache
    entry, so later processes loaded one of them for both: the first compiled. A lone
    world then woke threads, or a batch stepped on one thread."""
    env = {**os.environ, 'NUMBA_CACHE_DIR': str(tmp_path)}

    def layer(*worlds):
        return subprocess.run([sys.executable, '-c', _KERNELS, *map(str, worlds)], env=env,
                              capture_output=True, text=True, check=True).stdout.strip()
    assert layer(64, 1) != 'none'  # compiles both, the parallel one first
    assert layer(64) != 'none'  # both loaded from the cache
    assert layer(1) == 'none'


def test_openmp_threads_spin_briefly_unless_the_user_says_otherwise():
    """The batch kernels' threads sleep between calls rather than spin through a step's
    Python (docs/speed.md), and a user's own GOMP_SPINCOUNT is kept."""
    code = 'import os, fql_sim.shape_world; print(os.environ["GOMP_SPINCOUNT"])'
    env = {k: v for k, v in os.environ.items() if k != 'GOMP_SPINCOUNT'}
    ran = [subprocess.run([sys.executable, '-c', code], env=e, capture_output=True, text=True,
                          check=True).stdout.strip()
           for e in (env, {**env, 'GOMP_SPINCOUNT': '50'})]
    assert ran == ['2000', '50']
