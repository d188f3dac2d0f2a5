import numpy as np
import pytest

from fql_sim.config import WorldConfig
from fql_sim.maps import make_map
from fql_sim.rooms import (
    CORRIDOR_CELLS,
    DOOR_CELLS,
    FAMILIES,
    MIXED,
    connected,
    indoor_map,
    regions,
)

INDOOR = [*FAMILIES, MIXED]


def windows(grid, k):
    """(H-k+1, W-k+1): each k x k window of grid is all free."""
    free = (grid == 0).astype(int)
    s = np.pad(free.cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    return (s[k:, k:] - s[:-k, k:] - s[k:, :-k] + s[:-k, :-k]) == k * k


@pytest.mark.parametrize('family', INDOOR)
def test_a_family_is_seeded_walled_and_reachable_everywhere(family):
    for seed in range(20):
        grid = indoor_map(family, np.random.default_rng(seed))
        again = indoor_map(family, np.random.default_rng(seed))
        np.testing.assert_array_equal(grid, again)
        assert grid.shape == (40, 40) and grid.dtype == np.uint8
        assert grid[0].all() and grid[-1].all() and grid[:, 0].all() and grid[:, -1].all()
        labels = regions(grid)
        assert labels.max() == 1, f'{family} seed {seed}: {labels.max()} free regions'
        assert (grid == 0).sum() > 300  # a room to walk in, not a filled grid
    other = indoor_map(family, np.random.default_rng(99))
    assert not np.array_equal(other, indoor_map(family, np.random.default_rng(98)))


def test_corridors_are_50_to_100_cm_wide_everywhere():
    for seed in range(30):
        grid = indoor_map('corridors', np.random.default_rng(seed))
        narrow, wide = CORRIDOR_CELLS
        # Every free cell lies in a free square of the narrowest width ...
        covered = np.zeros(grid.shape, dtype=bool)
        for i, j in zip(*np.nonzero(windows(grid, narrow)), strict=True):
            covered[i:i + narrow, j:j + narrow] = True
        assert (covered == (grid == 0)).all(), f'seed {seed}: a passage narrower than 50 cm'
        # ... and no free square is wider than the widest: no open hall.
        assert not windows(grid, wide + 1).any(), f'seed {seed}: wider than 100 cm'


def test_rooms_doorways_are_60_to_90_cm():
    for seed in range(30):
        grid = indoor_map('rooms', np.random.default_rng(seed))
        inner = grid[1:-1, 1:-1]
        walls = [inner[:, j] for j in range(inner.shape[1]) if inner[:, j].sum() > 20] + \
            [inner[i] for i in range(inner.shape[0]) if inner[i].sum() > 20]
        assert walls, f'seed {seed}: no interior wall'
        for wall in walls:
            runs = np.diff(np.flatnonzero(np.diff(np.r_[1, wall, 1])))[::2]  # free runs
            gaps = runs[runs > 1]  # one free cell: where the other wall crosses
            assert len(gaps) and all(DOOR_CELLS[0] <= g <= DOOR_CELLS[1] for g in gaps), \
                f'seed {seed}: door widths {gaps}'


def test_pillars_are_single_cells():
    grid = indoor_map('pillars', np.random.default_rng(4))
    inner = grid[1:-1, 1:-1]
    neighbours = sum(np.roll(inner, s, a) for s in (1, -1) for a in (0, 1))
    assert inner.sum() >= 16 and not (neighbours[inner == 1]).any()  # legs touch no leg


def test_connected_fills_closed_off_pockets():
    grid = np.ones((7, 7), dtype=np.uint8)
    grid[1:4, 1:4] = 0  # 9 cells
    grid[5, 5] = 0  # a pocket of one
    out = connected(grid)
    assert out[5, 5] == 1 and (out[1:4, 1:4] == 0).all()


def test_the_world_draws_a_family_and_refuses_an_unknown_one():
    cfg = WorldConfig(map_family='corridors')
    np.testing.assert_array_equal(make_map(cfg, np.random.default_rng(3)).grid,
                                  indoor_map('corridors', np.random.default_rng(3)))
    with pytest.raises(ValueError, match="map_family must be one of blobs, rooms.*got 'hall'"):
        WorldConfig(map_family='hall')
    with pytest.raises(ValueError, match='at least 20 cells'):
        indoor_map('rooms', np.random.default_rng(0), size=10)
