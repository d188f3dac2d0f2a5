"""Corridors, where the as-built table misses its targets: survival / forward of the table
and the hand-written controller, as the robot runs them (bench_shape_world), in corridor
maps of one width at a time, then across the family's widths with the memory's side
sectors narrower or wider than the default 45 degrees.

    source ros2_ws/env.sh && python tests/bench/bench_corridors.py [--episodes 100]
        [--table params/q_table_shapes.yaml] [--sectors 15 25 35 45 60]

A corridor's walls lie along the heading, past the plane limit of all three sonars: only
the memory keeps a wall heard at a better angle, and what it keeps reads `near` or
`middle` on both sides.
"""

import argparse
import dataclasses

import numpy as np
from bench_shape_world import ROBOT

from fql_policy.evaluate import EVAL_SEED, run_episodes, summarise
from fql_policy.installed import params_file
from fql_policy.robot_run import as_the_robot_runs
from fql_sim import rooms
from fql_sim.config import make_world
from fql_sim.shape_world import SHAPE_CELL_M, shape_worlds


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--episodes', type=int, default=100)
    p.add_argument('--steps', type=int, default=1000)
    p.add_argument('--table', default=str(params_file('q_table_shapes.yaml')))
    p.add_argument('--sectors', type=float, nargs='+', default=[15.0, 25.0, 35.0, 45.0, 60.0])
    args = p.parse_args()
    policies, filt, remembered, look = as_the_robot_runs(args.table)
    config = make_world('hc_sr04', 'continuous', map_family='corridors', cell_m=SHAPE_CELL_M,
                        steps_per_episode=args.steps)
    seeds = [EVAL_SEED + k for k in range(args.episodes)]

    def run(name, memory=None):
        result = run_episodes(policies[name](), config, seeds, np.random.default_rng(0),
                              sonar_filter=filt, memory=memory or remembered, make=make,
                              look=look)[0]
        figures = summarise(result)
        return f"{figures['survival_rate']:.2f} / {figures['forward_fraction']:.2f}"

    def make(config, seeds, maps=None):
        return shape_worlds(config, seeds, ROBOT, maps)

    print(f'{args.table}, {args.episodes} corridor episodes of {args.steps} steps a row, '
          f'looks {"on" if look else "off"}\n')
    print('| width | table | hand-written |\n|---|---|---|')
    family_widths = rooms.CORRIDOR_CELLS
    try:
        for cells in range(family_widths[0], family_widths[1] + 1):
            rooms.CORRIDOR_CELLS = (cells, cells)  # the family's draw, at one width
            print(f'| {cells * SHAPE_CELL_M * 100:.0f} cm | {run("table")} | '
                  f'{run("hand-written")} |', flush=True)
    finally:
        rooms.CORRIDOR_CELLS = family_widths
    print('\n| memory side sector | table | hand-written |\n|---|---|---|')
    for sector in args.sectors:
        memory = dataclasses.replace(remembered, sector_deg=sector)
        print(f'| {sector:g} degrees | {run("table", memory)} | '
              f'{run("hand-written", memory)} |', flush=True)


if __name__ == '__main__':
    main()
