"""Example ROS maps drawn from shapes (ROS-free): map_server YAML and PGM at 5 cm a pixel,
as slam_toolbox and Nav2 write them, for the CR-6 (44 cm across its feet). The tools take
one with `--map`, the sim as `map_path`; the as-built bench runs them beside the families.

- pillar_lattice: a 6 m hall with legs on a 1.2 m lattice and a chair among them;
- corridor_loop: a 1.15 m corridor round the block of an 8 m room, with a dead end;
- office: four rooms behind 90 cm doors, with desks and chairs;
- slanted_hall: a 6 m hall cut by walls at 20 and 35 degrees, with a few legs.

Written into share/fql_sim/maps at build time from src/fql_sim/maps, which
`python -m fql_sim.example_maps src/fql_sim/maps` draws again.
"""

import sys
from pathlib import Path

import numpy as np

from fql_sim.ros_map import save_ros_map

RESOLUTION_M = 0.05
WALL_M = 0.10  # a wall's thickness: two pixels
LEG_M = 0.02  # a chair or table leg's radius
DOOR_M = 0.9


class Canvas:
    """A room of width x height m with its outer walls, in pixels of RESOLUTION_M, row 0
    at y = 0 (fql_sim.ros_map.RosMap's order)."""

    def __init__(self, width, height):
        cols, rows = round(width / RESOLUTION_M), round(height / RESOLUTION_M)
        self.blocked = np.zeros((rows, cols), dtype=bool)
        x = (np.arange(cols) + 0.5) * RESOLUTION_M
        y = (np.arange(rows) + 0.5) * RESOLUTION_M
        self.x, self.y = np.meshgrid(x, y)
        for x0, y0, x1, y1 in ((0, 0, width, 0), (width, 0, width, height),
                               (width, height, 0, height), (0, height, 0, 0)):
            self.wall(x0, y0, x1, y1)

    def wall(self, x0, y0, x1, y1, thick=WALL_M):
        """Every pixel whose centre lies within thick / 2 of the segment."""
        dx, dy = x1 - x0, y1 - y0
        t = np.clip(((self.x - x0) * dx + (self.y - y0) * dy) / (dx * dx + dy * dy), 0, 1)
        self.blocked |= np.hypot(self.x - x0 - t * dx, self.y - y0 - t * dy) <= thick / 2

    def box(self, x0, y0, x1, y1):
        self.blocked |= (self.x >= x0) & (self.x <= x1) & (self.y >= y0) & (self.y <= y1)

    def leg(self, x, y, radius=LEG_M):
        """A leg, at least its centre's pixel: a 4 cm leg is under one 5 cm pixel."""
        self.blocked |= np.hypot(self.x - x, self.y - y) <= radius
        i, j = int(y / RESOLUTION_M), int(x / RESOLUTION_M)
        self.blocked[i, j] = True

    def legs(self, x, y, across, along):
        """Four legs at the corners of an across x along rectangle from (x, y)."""
        for dx in (0.0, across):
            for dy in (0.0, along):
                self.leg(x + dx, y + dy)


def pillar_lattice():
    c = Canvas(6.0, 6.0)
    for x in np.arange(0.9, 5.6, 1.2):
        for y in np.arange(0.9, 5.6, 1.2):
            c.leg(x, y)
    c.legs(2.5, 2.5, 0.4, 0.4)  # a chair among them
    return c


def corridor_loop():
    c = Canvas(8.0, 8.0)
    c.box(1.2, 1.2, 6.8, 6.8)  # the block the corridor runs round
    c.blocked &= ~((c.x > 1.2) & (c.x < 4.0) & (c.y > 3.4) & (c.y < 4.6))  # a dead end in it
    return c


def office():
    c = Canvas(8.0, 6.0)
    # The walls between the four rooms, each span with a door.
    c.wall(4.0, 0.0, 4.0, 1.0)
    c.wall(4.0, 1.0 + DOOR_M, 4.0, 4.2)
    c.wall(4.0, 4.2 + DOOR_M, 4.0, 6.0)
    c.wall(0.0, 3.0, 1.2, 3.0)
    c.wall(1.2 + DOOR_M, 3.0, 5.6, 3.0)
    c.wall(5.6 + DOOR_M, 3.0, 8.0, 3.0)
    for x, y in ((0.3, 0.3), (4.4, 0.3), (0.3, 5.0), (5.9, 5.0)):  # desks on the walls
        c.box(x, y, x + 1.4, y + 0.7)
    for x, y in ((0.8, 1.4), (4.9, 1.4), (0.8, 4.2), (6.4, 4.2)):  # a chair at each
        c.legs(x, y, 0.4, 0.4)
    c.legs(2.0, 0.9, 0.8, 1.2)  # a table
    return c


def slanted_hall():
    c = Canvas(6.0, 6.0)
    c.wall(0.0, 3.8, 4.0, 3.8 + 4.0 * np.tan(np.radians(20.0)))
    c.wall(3.5, 0.0, 6.0, 2.5 * np.tan(np.radians(35.0)))
    for x, y in ((1.5, 1.5), (2.5, 2.2), (4.5, 4.5)):
        c.leg(x, y)
    return c


MAPS = {'pillar_lattice': pillar_lattice, 'corridor_loop': corridor_loop, 'office': office,
        'slanted_hall': slanted_hall}


def main(argv=None):
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        sys.exit('usage: python -m fql_sim.example_maps FOLDER')
    folder = Path(args[0])
    folder.mkdir(parents=True, exist_ok=True)
    for name, draw in MAPS.items():
        save_ros_map(folder / f'{name}.yaml', draw().blocked, RESOLUTION_M)
        print(f'wrote {folder / name}.yaml and .pgm')


if __name__ == '__main__':
    main()
