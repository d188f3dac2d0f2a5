"""A table in the world as built (fql_sim.shape_world), run as the robot runs it (its
recipe's filter, the memory on odometry, committed turns), against the hand-written
controller on the same input: survival / forward per family, at the nominal sonar and at
the worst corner of the sonar box (fql_sim.echoes.SONAR_BOX), as a markdown table.

    source ros2_ws/env.sh && python tests/bench/bench_shape_world.py [--episodes 100]
        [--corner-episodes 20] [--steps 1000] [--table params/q_table.yaml]
        [--families rooms pillars] [--maps room.yaml ...] [--example-maps] [--no-box]
        [--look | --no-look] [--look-start 2] [--soft-sofa] [--one-at-a-time]
        [--policies table]
        [--sonar-box-file box.yaml]

Each family's episodes run on the same unseen maps and starts for every policy and
corner. --sonar-box-file judges on a narrowed box (fql_sim.echoes.load_sonar_box); the
nominal column stays the default model. Prints env-steps/s of the whole run too.
"""

import argparse
import time
from pathlib import Path

import numpy as np
from ament_index_python.packages import get_package_share_directory

from fql_policy.evaluate import (
    EVAL_SEED,
    corner_runs,
    per_corner,
    run_episodes,
    summarise,
    worst_corner,
)
from fql_policy.installed import params_file
from fql_policy.roam import LookConfig
from fql_policy.robot_run import as_the_robot_runs
from fql_sim.config import make_world
from fql_sim.echoes import SONAR_BOX, load_sonar_box
from fql_sim.example_maps import MAPS as EXAMPLE_MAPS
from fql_sim.rooms import BLOBS, FAMILIES, MIXED
from fql_sim.shape_world import SHAPE_CELL_M, robot_as_built, shape_worlds

ROBOT = robot_as_built()


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--episodes', type=int, default=100)
    p.add_argument('--corner-episodes', type=int, default=20,
                   help='episodes at each of the 64 corners (the same first maps and starts)')
    p.add_argument('--steps', type=int, default=1000)
    p.add_argument('--table', default=str(params_file('q_table.yaml')))
    p.add_argument('--families', nargs='*', default=[BLOBS, *sorted(FAMILIES)])
    p.add_argument('--maps', nargs='+', default=[],
                   help='ROS maps (or text maps) to run too, each a row: random starts on it')
    p.add_argument('--example-maps', action='store_true',
                   help="also fql_sim's example maps (share/fql_sim/maps)")
    p.add_argument('--box', action=argparse.BooleanOptionalAction, default=True,
                   help='also the worst corner of the sonar box (64 runs a policy)')
    p.add_argument('--look', action=argparse.BooleanOptionalAction,
                   help='both policies with looks (fql_policy.roam; default: as the '
                   "table's run map says)")
    p.add_argument('--look-start', type=int, default=LookConfig.start,
                   help='looks before the first stride (default %(default)s; 0: none, as '
                   'before they were added)')
    p.add_argument('--soft-sofa', action='store_true',
                   help='the furniture family\'s sofa of fabric: no echo (fql_sim.rooms)')
    p.add_argument('--one-at-a-time', action='store_true',
                   help='also each number of the box at its low and its high, the others '
                   'nominal, on the nominal episodes\' maps and starts: what each one costs')
    p.add_argument('--policies', nargs='+', choices=('table', 'hand-written'),
                   default=['table', 'hand-written'], help='which to run (default both)')
    p.add_argument('--sonar-box-file', default='', help='the box of the corners (default '
                   'SONAR_BOX)')
    args = p.parse_args()
    try:
        box = load_sonar_box(args.sonar_box_file) if args.sonar_box_file else SONAR_BOX
        LookConfig(start=args.look_start)
    except ValueError as err:
        p.error(str(err))
    if args.soft_sofa and not {'furniture', MIXED} & set(args.families):
        p.error("--soft-sofa makes the furniture family's sofa fabric, and no family "
                f"given has one: --families {' '.join(args.families)}")
    singles = [{name: value} for name, (low, _, high, _) in sorted(box.items())
               for value in (low, high)]
    alone = []
    policies, filt, memory, look = as_the_robot_runs(args.table, args.look, args.look_start)

    def make(config, seeds, maps=None):
        return shape_worlds(config, seeds, ROBOT, maps)

    print(f'{args.table}, {args.episodes} episodes of {args.steps} steps a family '
          f'({args.corner_episodes} at each corner), filter {filt}, memory, committed '
          f'turns{", looks" if look else ""}{", soft sofas" if args.soft_sofa else ""}\n')
    print('| family | policy | nominal | worst corner | that corner |\n|---|---|---|---|---|')
    started, steps = time.perf_counter(), 0
    maps = list(args.maps)
    if args.example_maps:
        share = Path(get_package_share_directory('fql_sim')) / 'maps'
        maps += [str(share / f'{name}.yaml') for name in EXAMPLE_MAPS]
    rows = [(family, {'map_family': family}) for family in args.families] + \
        [(Path(m).stem, {'map_path': m}) for m in maps]
    for family, where in rows:
        config = make_world('hc_sr04', 'continuous', cell_m=SHAPE_CELL_M,
                            steps_per_episode=args.steps, soft_sofa=args.soft_sofa, **where)
        seeds = [EVAL_SEED + k for k in range(args.episodes)]
        for name in args.policies:
            policy = policies[name]

            def run(corners=None, policy=policy, config=config, seeds=seeds):
                nonlocal steps
                runs, each = corner_runs(seeds, corners)
                result = run_episodes(policy(), config, runs, np.random.default_rng(0),
                                      sonar_filter=filt, memory=memory, make=make,
                                      corner=each, look=look)
                steps += int(result[0]['steps'].sum())
                return result
            nominal = summarise(run()[0])
            few = seeds[:args.corner_episodes]
            worst = worst_corner(lambda corners, run=run, few=few: run(corners, seeds=few),
                                 box) if args.box else None
            cell = (f"{worst['survival_rate']:.2f} / {worst['forward_fraction']:.2f} | " +
                    ' '.join(f'{k} {v:g}' for k, v in sorted(worst['corner'].items()))
                    ) if worst else ' | '
            print(f"| {family} | {name} | {nominal['survival_rate']:.2f} / "
                  f"{nominal['forward_fraction']:.2f} | {cell} |", flush=True)
            if args.one_at_a_time:
                cells = per_corner(run(singles)[0], len(singles))
                alone.append(f'| {family} | {name} | ' + ' | '.join(
                    f"{c['survival_rate']:.2f} / {c['forward_fraction']:.2f}" for c in cells)
                    + ' |')
    if alone:
        print('\nEach number alone at its low, then its high, the others nominal:\n')
        print('| family | policy | ' + ' | '.join(f'{k} {v:g}' for c in singles
                                                  for k, v in c.items()) + ' |')
        print('|---|---|' + '---|' * len(singles))
        print('\n'.join(alone))
    print(f'\n{steps / (time.perf_counter() - started):,.0f} env-steps/s over the whole run')


if __name__ == '__main__':
    main()
