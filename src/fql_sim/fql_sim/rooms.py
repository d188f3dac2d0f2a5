"""Indoor maps: rooms with doorways, corridors, chair and table legs, furniture, walls at
any angle, and a mix of them, each drawn from a numpy Generator (ROS-free).

With the default 10 cm cells a 40 x 40 map is a 4 m square room. Every map has border
walls, and every free cell can be reached from every other (pockets that walls or
furniture closed off are filled), so any start can reach the whole map.
"""

import numba
import numpy as np

DOOR_CELLS = (6, 9)  # a doorway, cells: 60-90 cm
CORRIDOR_CELLS = (5, 10)  # a corridor's width, cells: 50-100 cm, the range


def rooms(rng, size):
    """Two rooms or four: a wall across the map, and most often a second one crossing
    it; each span of wall between two others has a doorway of DOOR_CELLS."""
    grid = np.zeros((size, size), dtype=np.uint8)
    lo, hi = size // 3, size - size // 3
    col = int(rng.integers(lo, hi))
    grid[:, col] = 1
    if rng.random() < 0.25:
        door_in(grid, rng, 1, col, 1, size - 1)
        return grid
    row = int(rng.integers(lo, hi))
    grid[row, :] = 1
    for axis, fixed, start, stop in ((0, row, 1, col), (0, row, col + 1, size - 1),
                                     (1, col, 1, row), (1, col, row + 1, size - 1)):
        door_in(grid, rng, axis, fixed, start, stop)
    return grid


def door_in(grid, rng, axis, fixed, start, stop):
    """A doorway in the wall at row `fixed` (axis 0) or column `fixed` (axis 1), in the
    span start..stop (exclusive); a span too short for a door is left whole."""
    width = int(rng.integers(DOOR_CELLS[0], DOOR_CELLS[1] + 1))
    room = stop - start - width
    if room < 2:
        return
    at = start + 1 + int(rng.integers(0, room - 1))
    if axis == 0:
        grid[fixed, at:at + width] = 0
    else:
        grid[at:at + width, fixed] = 0


def corridors(rng, size):
    """A corridor loop of one width in CORRIDOR_CELLS, with T-junctions that lead to
    dead ends: the rest is wall."""
    width = int(rng.integers(CORRIDOR_CELLS[0], CORRIDOR_CELLS[1] + 1))
    grid = np.ones((size, size), dtype=np.uint8)
    inset = 1 + int(rng.integers(0, 4))
    a, b = inset, size - 1 - inset - width  # the loop's outer corner, its far inner corner
    grid[a:a + width, a:b + width] = 0
    grid[b:b + width, a:b + width] = 0
    grid[a:b + width, a:a + width] = 0
    grid[a:b + width, b:b + width] = 0
    for _ in range(int(rng.integers(1, 4))):
        dead_end(grid, rng, width, a, b)
    return grid


def dead_end(grid, rng, width, a, b):
    """A branch of the corridor's width from one run of the loop into the block inside
    it, ending short of the far run: a T-junction and a dead end. A branch that would
    not leave a wall between it and every other corridor is not built."""
    lo, hi = a + width + 1, b - 1  # where a branch may lie across its run
    if hi - lo < width:
        return
    along = int(rng.integers(lo, hi - width + 1))
    length = int(rng.integers(width, b - a - width - 1))  # at least one wall cell short
    side = int(rng.integers(0, 4))
    first = a + width if side in (0, 2) else b - length  # the branch's span along itself
    span = slice(first, first + length)
    across = slice(along, along + width)
    rows, cols = (span, across) if side < 2 else (across, span)
    # The branch and a cell around it must be wall, but for its mouth on the run.
    grow = [(1, 0), (0, 1), (1, 0), (0, 1)][side]  # the mouth's side does not grow
    top = rows.start - 1 + grow[0] * (side == 0)
    bottom = rows.stop + 1 - grow[0] * (side == 1)
    left = cols.start - 1 + grow[1] * (side == 2)
    right = cols.stop + 1 - grow[1] * (side == 3)
    if grid[top:bottom, left:right].all():
        grid[rows, cols] = 0


def pillars(rng, size):
    """Chairs (four legs at the corners of a 40 cm square) and tables (four legs of a
    60-120 cm top): single cells, the size of the legs to a 10 cm grid."""
    grid = np.zeros((size, size), dtype=np.uint8)
    for _ in range(int(rng.integers(1, 3))):
        legs(grid, rng, int(rng.integers(6, 10)), int(rng.integers(8, 13)))
    for _ in range(int(rng.integers(3, 7))):
        legs(grid, rng, 4, 4)
    return grid


def legs(grid, rng, rows, cols):
    """Four one-cell legs at the corners of a rows x cols footprint, placed at random
    where the footprint and a cell around it are clear: furniture does not overlap."""
    size = grid.shape[0]
    for _ in range(20):
        i = int(rng.integers(2, size - 2 - rows))
        j = int(rng.integers(2, size - 2 - cols))
        if not grid[i - 1:i + rows + 1, j - 1:j + cols + 1].any():
            for di in (0, rows - 1):
                for dj in (0, cols - 1):
                    grid[i + di, j + dj] = 1
            return


def furniture(rng, size):
    """Cabinets, beds and shelves against the walls, and one or two blocks in the middle
    of the room: the first a sofa, which WorldConfig.soft_sofa makes fabric (no echo), the
    second a desk. Returns (grid, the sofa's cells)."""
    grid = np.zeros((size, size), dtype=np.uint8)
    for _ in range(int(rng.integers(3, 7))):
        depth, length = int(rng.integers(3, 7)), int(rng.integers(5, 16))
        at = int(rng.integers(1, size - 1 - length))
        side = int(rng.integers(0, 4))
        if side == 0:
            grid[1:1 + depth, at:at + length] = 1
        elif side == 1:
            grid[size - 1 - depth:size - 1, at:at + length] = 1
        elif side == 2:
            grid[at:at + length, 1:1 + depth] = 1
        else:
            grid[at:at + length, size - 1 - depth:size - 1] = 1
    soft = np.zeros((size, size), dtype=bool)
    for block in range(int(rng.integers(1, 3))):
        h, w = int(rng.integers(3, 7)), int(rng.integers(4, 10))
        i, j = (int(rng.integers(size // 4, size - size // 4 - k)) for k in (h, w))
        grid[i:i + h, j:j + w] = 1
        soft[i:i + h, j:j + w] = block == 0
    return grid, soft


def slanted(rng, size):
    """Two to four long walls at random angles, rasterised: every cell that a wall's
    centre line passes through is filled."""
    grid = np.zeros((size, size), dtype=np.uint8)
    for _ in range(int(rng.integers(2, 5))):
        centre = rng.uniform(size * 0.2, size * 0.8, size=2)
        angle = rng.uniform(0.0, np.pi)
        half = rng.uniform(size * 0.15, size * 0.35)
        wall_line(grid, centre, angle, half)
    return grid


def wall_line(grid, centre, angle, half):
    """Fill the cells under the segment of half-length `half` cells through `centre`
    (row, column) at `angle` (radians from the column axis)."""
    t = np.linspace(-half, half, int(8 * half) + 2)  # 1/8-cell steps miss no cell
    i = np.floor(centre[0] + t * np.sin(angle)).astype(int)
    j = np.floor(centre[1] + t * np.cos(angle)).astype(int)
    inside = (i >= 0) & (i < grid.shape[0]) & (j >= 0) & (j < grid.shape[1])
    grid[i[inside], j[inside]] = 1


FAMILIES = {
    'rooms': rooms,
    'corridors': corridors,
    'pillars': pillars,
    'furniture': furniture,
    'slanted': slanted,
}
ON_AXES = ('rooms', 'corridors', 'pillars', 'furniture')  # every wall along a row or column
MIXED = 'indoor'  # each map drawn from one of FAMILIES, chosen at random
BLOBS = 'blobs'  # fql_sim.maps.generate_map: the paper's random clusters
MAP_FAMILIES = (BLOBS, *FAMILIES, MIXED)


def indoor_map(family, rng, size=40):
    """A (size, size) uint8 map of an indoor family, or of a random one (MIXED)."""
    return indoor_room(family, rng, size)[0]


def indoor_room(family, rng, size=40):
    """(indoor_map's grid, its soft cells (size, size) bool: blocked cells of fabric, the
    family drawn)."""
    if size < 20:
        raise ValueError(f'indoor maps need a size of at least 20 cells, got {size}')
    if family == MIXED:
        family = sorted(FAMILIES)[int(rng.integers(0, len(FAMILIES)))]
    try:
        draw = FAMILIES[family]
    except KeyError:
        raise ValueError(f'map family must be one of {", ".join(MAP_FAMILIES[1:])}, '
                         f'got {family!r}') from None
    drawn = draw(rng, size)
    grid, soft = drawn if isinstance(drawn, tuple) else (drawn, np.zeros(drawn.shape, bool))
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = 1
    return connected(grid), soft, family


def connected(grid):
    """grid with every free cell outside its largest 4-connected free region filled."""
    labels = regions(grid)
    counts = np.bincount(labels.ravel())
    counts[0] = 0  # label 0: obstacles
    out = grid.copy()
    out[(labels != counts.argmax()) & (grid == 0)] = 1
    return out


def regions(grid):
    """Labels (H, W) of the 4-connected free regions, 1, 2, ... in the order of their
    first cell row by row; 0 on obstacles."""
    return _regions(np.ascontiguousarray(grid) == 0)


@numba.njit(cache=True, nogil=True)
def _regions(free):
    """Compiled: the flood fill in Python cost 6 ms a 40 x 40 map, as long as drawing it."""
    h, w = free.shape
    labels = np.zeros((h, w), dtype=np.int64)
    stack = np.empty((h * w, 2), dtype=np.int64)
    label = 0
    for si in range(h):
        for sj in range(w):
            if not free[si, sj] or labels[si, sj]:
                continue
            label += 1
            labels[si, sj] = label
            stack[0, 0], stack[0, 1] = si, sj
            top = 1
            while top:
                top -= 1
                i, j = stack[top, 0], stack[top, 1]
                for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
                    if 0 <= a < h and 0 <= b < w and free[a, b] and not labels[a, b]:
                        labels[a, b] = label
                        stack[top, 0], stack[top, 1] = a, b
                        top += 1
    return labels
