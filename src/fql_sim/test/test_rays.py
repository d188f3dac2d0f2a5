"""The compiled ray caster against a plain numpy traversal from cell centres (the
tables' first implementation), bit for bit, on random maps and angles."""

import numpy as np

from fql_sim.maps import generate_map
from fql_sim.rays import CORNER, X_FACE, Y_FACE, cast, ray_hits


def reference(grid, angle, max_cells):
    """Amanatides and Woo from every cell centre at once, one angle."""
    h, w = grid.shape
    i, j = (a.ravel() for a in np.mgrid[0:h, 0:w])
    dx, dy = np.cos(angle), np.sin(angle)
    dx, dy = (0.0 if abs(d) < 1e-12 else d for d in (dx, dy))

    def axis(d):
        return (0, np.inf, np.inf) if d == 0 else (int(np.sign(d)), 1 / abs(d), 0.5 / abs(d))

    (sx, tdx, tx0), (sy, tdy, ty0) = axis(dx), axis(dy)

    def occupied(a, b):
        return grid[np.clip(a, 0, h - 1), np.clip(b, 0, w - 1)] == 1

    dist = np.where(grid[i, j] == 1, 0.0, np.inf)
    kind = np.full(i.size, CORNER)
    tx, ty = np.full(i.size, tx0), np.full(i.size, ty0)
    live = np.isinf(dist)
    while live.any():
        t = np.minimum(tx, ty)
        live &= t <= max_cells
        step_x, step_y = live & (tx <= t + 1e-9), live & (ty <= t + 1e-9)
        both = step_x & step_y
        ox, oy = step_x & occupied(i, j + sx), step_y & occupied(i + sy, j)
        od = both & occupied(i + sy, j + sx)
        hit = (ox | oy | od) & np.isinf(dist)
        dist[hit] = t[hit]
        point = np.where(ox & oy, CORNER,
                         np.where(ox & od, X_FACE, np.where(oy & od, Y_FACE, CORNER)))
        kind[hit] = np.where(both, point, np.where(ox, X_FACE, Y_FACE))[hit]
        i, j = np.where(step_y, i + sy, i), np.where(step_x, j + sx, j)
        tx, ty = np.where(step_x, tx + tdx, tx), np.where(step_y, ty + tdy, ty)
        live &= np.isinf(dist) & (i >= 0) & (i < h) & (j >= 0) & (j < w)
    return dist.reshape(h, w), kind.reshape(h, w)


def test_tables_equal_the_reference_traversal():
    rng = np.random.default_rng(1)
    for trial in range(6):
        grid = generate_map(rng, 40)
        if trial % 2:
            grid[rng.random(grid.shape) < 0.1] = 1  # single cells: many lone corners
        angles = np.concatenate([np.radians(np.arange(0, 360, 7.5)), rng.uniform(0, 7, 4)])
        max_cells = [5.0, 25.0, 42.0][trial % 3]
        dist, kind = ray_hits(grid, angles, max_cells)
        for a, angle in enumerate(angles):
            want_dist, want_kind = reference(grid, angle, max_cells)
            assert np.array_equal(dist[a], want_dist)
            hit = np.isfinite(want_dist)
            assert np.array_equal(kind[a][hit], want_kind[hit])


def test_stacked_maps_cast_as_one_by_one():
    rng = np.random.default_rng(2)
    maps = [generate_map(rng, 20) for _ in range(3)]
    u, v, a = rng.uniform(1, 19, 30), rng.uniform(1, 19, 30), rng.uniform(0, 7, 30)
    which = np.arange(30) % 3
    dist, kind = cast(np.concatenate(maps), u, v, a, 30, row0=which * 20)
    for n in range(30):
        d, k = cast(maps[which[n]], u[n:n + 1], v[n:n + 1], a[n:n + 1], 30)
        assert (dist[n], kind[n]) == (d[0], k[0])


def _box():
    grid = np.zeros((10, 10), dtype=np.uint8)
    grid[5, 5] = 1
    return grid


def test_a_face_hit_near_its_edge_is_a_corner_and_elsewhere_a_face():
    # Along +u at v = 5.2, 5.5 and 5.8: 0.2 cells from the box's top edge, mid-face,
    # 0.2 from its bottom edge.
    dist, kind = cast(_box(), [2.5] * 3, [5.2, 5.5, 5.8], [0.0] * 3, 20, edge=0.3)
    assert list(dist) == [2.5, 2.5, 2.5]
    assert list(kind) == [CORNER, X_FACE, CORNER]
    assert list(cast(_box(), [2.5] * 3, [5.2, 5.5, 5.8], [0.0] * 3, 20)[1]) == [X_FACE] * 3
    dist, kind = cast(_box(), [5.1, 5.5], [2.5, 2.5], [np.pi / 2] * 2, 20, edge=0.3)
    assert list(dist) == [2.5, 2.5]
    assert list(kind) == [CORNER, Y_FACE]


def test_a_wall_that_goes_on_flat_has_no_edge_and_a_corner_into_another_wall_has():
    wall = _box()
    wall[4, 5] = wall[6, 5] = 1
    assert list(cast(wall, [2.5] * 2, [5.2, 5.8], [0.0] * 2, 20, edge=0.3)[1]) == [X_FACE] * 2
    wall[4, 4] = 1  # a wall across the ray's side, meeting this one above the hit
    assert list(cast(wall, [2.5] * 2, [5.2, 5.8], [0.0] * 2, 20, edge=0.3)[1]) == [CORNER, X_FACE]


def test_edges_change_no_distance_on_random_maps():
    grid = generate_map(np.random.default_rng(3), 40)
    angles = np.random.default_rng(4).uniform(-np.pi, np.pi, 40)
    plain, plain_kind = ray_hits(grid, angles, 30)
    dist, kind = ray_hits(grid, angles, 30, edge=0.3)
    np.testing.assert_array_equal(dist, plain)
    changed = kind != plain_kind
    assert changed.any() and (kind[changed] == CORNER).all()
