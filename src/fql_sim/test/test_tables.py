"""The per-cell tables against the whole-map construction they replaced (every direction
cast from every cell centre, then the cone's nearest echo), bit for bit; and the batched
world's lazy tables against built ones."""

import numpy as np
import pytest

from fql_sim.batched import BatchedGridWorld
from fql_sim.config import WorldConfig
from fql_sim.maps import make_map
from fql_sim.rays import ray_hits
from fql_sim.sonar import heard, preset, sonar_rays
from fql_sonar.fuzzy import fuzzy_reward
from fql_sonar.ranges import to_centimetres

CONFIGS = [{}, preset('hc_sr04'), dict(preset('hc_sr04'), turn_deg=15.0),
           dict(turn_deg=30.0, forward_cells=2, quantum_m=0.01, specular_deg=40.0)]


def reference(grid, cfg):
    """(sonar (K, H, W, 3), blocked (K, H, W), rewards (K, H, W)) as the maps built them:
    each direction (to 1e-9 rad) cast once, from every cell."""
    heading = np.radians(cfg.turn_deg) * np.arange(cfg.headings)
    rays = sonar_rays(cfg, heading)
    angles = np.concatenate([rays.ravel(), heading])
    keys = np.round(np.mod(angles, 2 * np.pi), 9) % np.round(2 * np.pi, 9)
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    max_cells = cfg.max_range_m / cfg.cell_m + 2 * cfg.forward_cells
    dist, kind = ray_hits(grid, angles[first], max_cells, edge=cfg.edge_m / cfg.cell_m)
    dist, kind = dist[inverse], kind[inverse]
    shape = rays.shape + grid.shape
    sonar = heard(dist[:rays.size].reshape(shape), kind[:rays.size].reshape(shape), rays, cfg,
                  axis=2).transpose(0, 2, 3, 1)
    moves = np.rint(cfg.forward_cells * np.stack([np.sin(heading), np.cos(heading)], 1))
    blocked = dist[rays.size:] < np.hypot(moves[:, 0], moves[:, 1])[:, None, None]
    rewards = fuzzy_reward(to_centimetres(sonar, cfg.min_range_m, cfg.max_range_m))
    return sonar, blocked, rewards


@pytest.mark.parametrize('fields', CONFIGS)
def test_map_tables_equal_the_whole_map_construction(fields):
    cfg = WorldConfig(**fields)
    for seed in range(3):
        world_map = make_map(cfg, np.random.default_rng(seed))
        for got, want in zip(world_map.tables, reference(world_map.grid, cfg), strict=True):
            assert np.array_equal(got, want)


@pytest.mark.parametrize('fields', CONFIGS[:2])
def test_lazy_batched_tables_equal_lent_ones_and_cover_only_visited_cells(fields):
    cfg = WorldConfig(**fields)
    seeds = list(range(6))
    built = [make_map(cfg, np.random.default_rng(s)) for s in seeds]
    for m in built:
        assert m.tables  # built now: the second world borrows them
    lazy = BatchedGridWorld(cfg, seeds, maps=[make_map(cfg, np.random.default_rng(s))
                                              for s in seeds])
    lent = BatchedGridWorld(cfg, seeds, maps=built)
    assert lazy.used == 0 and lent.used == sum(m.grid.size for m in built)
    assert np.array_equal(lazy.reset(), lent.reset())
    visited = {(n, *lazy.cells[n]) for n in range(len(seeds))}
    actions = np.random.default_rng(0).choice(3, p=[0.6, 0.2, 0.2], size=(300, len(seeds)))
    for a in actions:
        got, want = lazy.step(a), lent.step(a)
        for x, y in zip(got[:4], want[:4], strict=True):
            assert np.array_equal(x, y)
        visited |= {(n, *got[4]['cells'][n]) for n in range(len(seeds))}
        visited |= {(n, *lazy.cells[n]) for n in range(len(seeds))}  # after resets
    assert lazy.used == len(visited) < lent.used / 5


def test_a_bad_action_is_refused_and_moves_nobody():
    world = BatchedGridWorld(WorldConfig(), [1, 2, 3])
    world.reset()
    cells, headings = world.cells.copy(), world.headings.copy()
    with pytest.raises(ValueError, match='0, 1 or 2'):
        world.step([2, 1, 5])
    assert np.array_equal(world.cells, cells) and np.array_equal(world.headings, headings)
    assert (world.steps == 0).all()
