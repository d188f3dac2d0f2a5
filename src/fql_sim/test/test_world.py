import math
import re

import numpy as np
import pytest

from fql_sim.batched import BatchedGridWorld
from fql_sim.config import WorldConfig
from fql_sim.maps import WorldMap, generate_map, load_map, with_walls
from fql_sim.motion import motion
from fql_sim.sonar import preset
from fql_sim.world import GridWorld
from fql_sonar import Action
from fql_sonar.reward import RewardConfig

EAST, NORTH_EAST = 0, 1  # heading indices for 45 degree turns


def world(grid, **overrides):
    cfg = WorldConfig(**overrides)
    return GridWorld(cfg, seed=0, world_map=WorldMap(with_walls(grid), cfg))


def test_rays_in_an_empty_room():
    w = world(np.zeros((7, 7)))
    obs = w.place((3, 3), EAST)
    # front: 2.5 cells to the wall column; diagonals: 2.5 * sqrt(2) to the corner.
    np.testing.assert_allclose(obs, [0.25 * math.sqrt(2), 0.25, 0.25 * math.sqrt(2)], rtol=1e-12)


def test_ray_stops_at_the_first_obstacle():
    grid = np.zeros((9, 9))
    grid[4, 6] = 1  # two cells east of (4, 4)
    grid[6, 4] = 1  # north of (4, 4): +y is +row
    w = world(grid)
    left, front, right = w.place((4, 4), EAST)
    assert front == pytest.approx(0.15)
    assert right == pytest.approx(0.35 * math.sqrt(2))  # the wall corner
    left, front, right = w.place((4, 4), 2)  # facing north: the obstacle is in front
    assert front == pytest.approx(0.15)
    assert right == pytest.approx(0.35 * math.sqrt(2))  # north-east, to the wall corner


def test_nothing_in_range_is_inf():
    w = world(np.zeros((60, 60)))
    obs = w.place((30, 30), EAST)
    assert np.all(np.isinf(obs))


def test_cone_takes_the_minimum():
    grid = np.zeros((9, 9))
    grid[5, 7] = 1  # 11 degrees left of the front ray from (4, 2)
    narrow = world(grid).place((4, 2), EAST)
    wide = world(grid, cone_deg=30.0).place((4, 2), EAST)
    assert narrow[1] == pytest.approx(0.55)  # the wall
    assert wide[1] == pytest.approx(0.45 / math.cos(math.radians(15)))  # the cone's edge


def test_forward_turns_and_contact():
    grid = np.zeros((7, 7))
    grid[3, 5] = 1
    w = world(grid)
    w.place((3, 3), EAST)
    _, _, term, _, info = w.step(Action.FORWARD)
    assert (term, info['cell']) == (False, (3, 4))
    obs, reward, term, _, info = w.step(Action.FORWARD)
    assert term and info['collision']
    assert info['cell'] == (3, 4)  # stops at contact
    assert obs[1] == 0.0  # the front sonar touches the obstacle
    assert reward == -100.0


def test_turns_rotate_in_place():
    w = world(np.zeros((7, 7)))
    w.place((3, 3), EAST)
    w.step(Action.TURN_LEFT)
    assert w.heading == NORTH_EAST and w.pose()[2] == pytest.approx(math.pi / 4)
    w.step(Action.TURN_RIGHT)
    w.step(Action.TURN_RIGHT)
    assert w.heading == 7 and tuple(w.cell) == (3, 3)


def test_corner_between_two_obstacles_is_contact():
    grid = np.zeros((7, 7))
    grid[3, 4] = grid[4, 3] = 1
    w = world(grid)
    w.place((3, 3), NORTH_EAST)
    assert w.step(Action.FORWARD)[2]


def test_walls_stop_the_robot():
    w = world(np.zeros((5, 5)))
    w.place((2, 3), EAST)
    assert w.step(Action.FORWARD)[2]
    assert w.grid[0].all() and w.grid[-1].all() and w.grid[:, 0].all() and w.grid[:, -1].all()


def test_truncation_at_the_step_limit():
    w = world(np.zeros((7, 7)), steps_per_episode=3)
    w.place((3, 3), EAST)
    flags = [w.step(Action.TURN_LEFT)[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]


def test_fuzzy_reward_and_without():
    grid = np.zeros((60, 60))
    w = world(grid, reward=RewardConfig(turn_cost=0.0))
    w.place((30, 30), EAST)
    assert w.step(Action.TURN_LEFT)[1] == 20.0  # all far
    assert w.step(Action.FORWARD)[1] == 20.0
    w = world(grid, reward=RewardConfig(fuzzy=False, turn_cost=0.0))
    w.place((30, 30), EAST)
    assert w.step(Action.TURN_LEFT)[1] == 0.0


def test_turn_cost_lowers_turns_only():
    w = world(np.zeros((60, 60)), reward=RewardConfig(turn_cost=2.0))
    w.place((30, 30), EAST)
    assert w.step(Action.TURN_RIGHT)[1] == 18.0
    assert w.step(Action.FORWARD)[1] == 20.0
    assert w.peek(Action.TURN_LEFT)[1] == 18.0


def test_same_seed_same_rollout():
    def rollout(seed):
        w = GridWorld(WorldConfig(noise_m=0.02, dropout=0.1), seed=seed)
        out = [w.reset()[0]]
        actions = np.random.default_rng(1).integers(3, size=300)
        for a in actions:
            obs, _, term, trunc, _ = w.step(a)
            out.append(obs)
            if term or trunc:
                out.append(w.reset()[0])
        return np.array(out), w.grid

    (a, grid_a), (b, grid_b), (_, grid_c) = rollout(5), rollout(5), rollout(6)
    assert np.array_equal(grid_a, grid_b) and np.array_equal(a, b, equal_nan=True)
    assert not np.array_equal(grid_a, grid_c)


def test_reset_starts_on_a_free_cell():
    w = GridWorld(seed=2)
    for _ in range(50):
        _, info = w.reset()
        assert w.grid[info['cell']] == 0


@pytest.mark.parametrize('sonar', [
    {}, {'noise_m': 0.01, 'dropout': 0.05}, preset('hc_sr04'), {'new_map_on_reset': True}],
    ids=['ideal', 'noisy', 'hc_sr04', 'new maps'])
def test_batched_equals_single_worlds(sonar):
    cfg = WorldConfig(**sonar)
    seeds = [3, 4, 5, 6]
    singles = [GridWorld(cfg, seed=s) for s in seeds]
    batch = BatchedGridWorld(cfg, seeds)
    obs = batch.reset()
    assert np.array_equal(obs, [w.reset()[0] for w in singles])
    rng = np.random.default_rng(0)
    for _ in range(1500):
        actions = rng.integers(3, size=len(seeds))
        obs, reward, term, trunc, info = batch.step(actions)
        for n, w in enumerate(singles):
            o, r, te, tr, _ = w.step(actions[n])
            assert np.array_equal(info['final_obs'][n], o)
            assert (r, te, tr) == (reward[n], term[n], trunc[n])
            if te or tr:
                o, _ = w.reset()
            assert np.array_equal(obs[n], o)
            assert np.array_equal(batch.maps[n].grid, w.grid)


def test_generated_map_has_walls_and_clusters():
    grid = generate_map(np.random.default_rng(0), clusters=8, cluster_radius=3, density=0.7)
    assert grid.shape == (40, 40)
    inner = grid[1:-1, 1:-1]
    assert 0.02 < inner.mean() < 0.3
    assert generate_map(np.random.default_rng(0), clusters=0)[1:-1, 1:-1].sum() == 0


def test_generated_map_draws_as_cluster_by_cluster_did():
    """The maps of every seed (experiments, shipped tables) must not change: one draw
    for all clusters, against the loop that drew a centre and a fill per cluster."""
    def one_by_one(rng, size, clusters, radius, density):
        grid = np.zeros((size, size), dtype=np.uint8)
        rows, cols = np.mgrid[0:size, 0:size]
        for _ in range(clusters):
            ci, cj = rng.uniform(1, size - 1, size=2)
            blob = (rows - ci) ** 2 + (cols - cj) ** 2 <= radius**2
            grid[blob & (rng.random((size, size)) < density)] = 1
        return with_walls(grid)

    for seed in range(300):
        for shape in ((40, 8, 3.0, 0.7), (40, 14, 3.0, 0.7), (17, 5, 2.5, 0.4), (40, 0, 3.0, 0.7)):
            a, b = np.random.default_rng(seed), np.random.default_rng(seed)
            assert np.array_equal(generate_map(a, *shape), one_by_one(b, *shape))
            assert a.random() == b.random()  # and the stream goes on alike


def test_load_map_text_and_npy(tmp_path):
    text = tmp_path / 'm.txt'
    text.write_text('# a room\n0000\n0010\n0000\n0000\n')
    grid = load_map(text)
    assert grid.shape == (4, 4) and grid[1, 2] == 1 and grid[0].all()
    npy = tmp_path / 'm.npy'
    np.save(npy, np.zeros((5, 6), dtype=int))
    assert load_map(npy).shape == (5, 6)


@pytest.mark.parametrize(
    ('content', 'message'),
    [('000\n01\n000\n', 'rows differ'), ('000\n020\n000\n', 'only 0'), ('0x0\n', 'cannot read')],
)
def test_load_map_refuses_bad_files(tmp_path, content, message):
    path = tmp_path / 'bad.txt'
    path.write_text(content)
    with pytest.raises(ValueError, match=message):
        load_map(path)


def test_bad_config_is_refused():
    with pytest.raises(ValueError, match='turn_deg must divide 360'):
        WorldConfig(turn_deg=50)
    with pytest.raises(ValueError, match='min_range_m'):
        WorldConfig(min_range_m=3.0)
    with pytest.raises(ValueError, match=r'edge_m must be in \[0, cell_m / 2\]'):
        WorldConfig(edge_m=0.06)


def test_new_maps_each_episode_and_given_maps_are_refused_together():
    cfg = WorldConfig(new_map_on_reset=True)
    with pytest.raises(ValueError, match='new_map_on_reset draws every map'):
        BatchedGridWorld(cfg, [0], maps=[GridWorld(cfg, seed=0).map])


def test_a_map_with_nowhere_to_start_is_refused():
    cfg = WorldConfig()
    full = WorldMap(np.ones((cfg.size, cfg.size), dtype=np.int8), cfg)
    with pytest.raises(ValueError, match='no free cell to start from'):
        BatchedGridWorld(cfg, [0, 1], maps=[GridWorld(cfg, seed=0).map, full])


@pytest.mark.parametrize('sonar', [{}, preset('hc_sr04'),
                                   {**preset('hc_sr04'), 'new_map_on_reset': True}],
                         ids=['ideal', 'hc_sr04', 'new maps'])
def test_batched_equals_single_worlds_in_continuous_motion(sonar):
    cfg = WorldConfig(**sonar, **motion('continuous'), steps_per_episode=200)
    seeds = [3, 4, 5]
    singles = [GridWorld(cfg, seed=s) for s in seeds]
    batch = BatchedGridWorld(cfg, seeds)
    obs = batch.reset()
    assert np.array_equal(obs, [w.reset()[0] for w in singles])
    rng = np.random.default_rng(0)
    collisions = 0
    for _ in range(600):
        actions = rng.choice(3, size=len(seeds), p=[0.8, 0.1, 0.1])
        obs, reward, term, trunc, info = batch.step(actions)
        for n, w in enumerate(singles):
            o, r, te, tr, i = w.step(actions[n])
            assert np.array_equal(info['final_obs'][n], o)
            assert (r, te, tr) == (reward[n], term[n], trunc[n])
            assert np.array_equal(info['xy'][n], w.xy) and info['theta'][n] == w.theta
            assert tuple(info['cells'][n]) == i['cell']
            assert info['headings'][n] == w.heading
            collisions += te
            if te or tr:
                o, _ = w.reset()
            assert np.array_equal(obs[n], o)
            assert np.array_equal(batch.maps[n].grid, w.grid)
    assert collisions > 10  # the rollouts did reach walls


@pytest.mark.parametrize('suffix', ['.npy', '.txt'])
def test_a_map_over_the_size_limit_is_refused_before_it_is_read(tmp_path, suffix):
    from fql_sim.maps import MAX_SIDE

    path = tmp_path / f'big{suffix}'
    if suffix == '.npy':
        np.save(path, np.zeros((2 * MAX_SIDE, 3), dtype=np.int8))
    else:
        path.write_text(('0' * (MAX_SIDE + 1) + '\n') * 3)
    shape = (2 * MAX_SIDE, 3) if suffix == '.npy' else (3, MAX_SIDE + 1)
    with pytest.raises(ValueError, match=re.escape(f'its shape is {shape}: a map has at most')):
        load_map(path)


def test_a_text_map_of_too_many_bytes_is_refused_unread(tmp_path):
    from fql_sim.maps import MAX_TEXT_BYTES

    path = tmp_path / 'huge.txt'
    with open(path, 'wb') as f:
        f.truncate(MAX_TEXT_BYTES + 1)  # sparse: no time spent writing it
    with pytest.raises(ValueError, match='more than a map of 1000 x 1000 cells'):
        load_map(path)
