"""How far your sonars hear a convex edge (the sonar box's edge_m), from bags of the
robot walking straight at a box's corner.

Stand a hard box (cardboard or wood, 30 cm a side or more) with one vertical corner
towards the robot, 1.5-2 m ahead, its faces 45 degrees off the robot's heading, and
nothing else within 1 m behind or beside it. Walk the robot straight at the corner
until it is about 20 cm away, and record it (bash ros2_ws/run_robot.sh --record, the
robot driven forward by hand). The faces lie 45 degrees off the front sonar's axis,
past the plane limit, so all the front sonar hears of the box is the corner's
diffraction. Each stretch of forward commands (cmd_vel linear.x > 0, no turn) in a bag
is one approach, to half a second after its last command (the driver's cmd_vel_timeout:
then it stands); a bag with no cmd_vel is one approach.

    edge_reach runs/corner1 runs/corner2 runs/corner3
    edge_reach runs/corner* --box box.yaml      (sets box.yaml's edge_m, keeps the rest)

An approach's reach is the first reading of the steady run of front echoes that came
nearest: in a run each reading is at most --step m a reading shorter than the one
before and at most --noise m longer, with at most --gap readings between (lost or
stray), and a run of fewer than --steady readings is no echo of the corner (crosstalk,
a touch).
Reading a bag needs the extras (rosbags): bash ros2_ws/setup.sh --extras.
"""

import argparse
import json
import os
import sys
import tempfile
from collections import namedtuple
from pathlib import Path

import numpy as np
import yaml

from fql_sim.echoes import load_sonar_box
from fql_sim.sonar_stats import read_bag

GAP = 2  # readings a run may skip: --gap
HOLD_S = 0.5  # s a command moves the robot: the driver's cmd_vel_timeout


def nearest_run(r_m, **rule):
    """The indices of the steady run of echoes that came nearest, or None (steady_runs):
    the corner's, its first reading the reach."""
    r_m = np.asarray(r_m, dtype=float)
    runs = steady_runs(r_m, **rule)
    return min(runs, key=lambda run: r_m[run[-1]]) if runs else None


def steady_runs(r_m, step_m=0.1, noise_m=0.03, gap=GAP, steady=5):
    """The index lists of the runs of echoes of at least `steady` readings. In a run each
    reading is at most step_m a reading shorter than the one before and at most noise_m
    longer, with at most gap readings between (lost, or stray); a reading that fits two
    runs joins the longer."""
    r_m = np.asarray(r_m, dtype=float)
    runs, open_runs = [], []
    for k in np.flatnonzero(np.isfinite(r_m) & (r_m > 0)):
        # A stray reading (crosstalk) between two of a run's is one it skips.
        open_runs = [run for run in open_runs if k - run[-1] - 1 <= gap]
        fits = [run for run in open_runs
                if r_m[run[-1]] - step_m * (k - run[-1]) <= r_m[k] <= r_m[run[-1]] + noise_m]
        if fits:
            max(fits, key=len).append(k)
        else:
            runs.append([k])
            open_runs.append(runs[-1])
    return [run for run in runs if len(run) >= steady]


def forward(cmd_x, cmd_z):
    return (cmd_x > 0) & (cmd_z == 0)


def turning(cmd_x, cmd_z):
    return (cmd_x == 0) & (cmd_z != 0)


def approaches(t_s, cmd_t_s, cmd_x, cmd_z, moving=forward, hold_s=HOLD_S):
    """Index arrays of the readings (at times t_s) taken while the last command, at
    most hold_s before, moved the robot as `moving` says (forward: straight on), one per
    stretch of such commands; all of them if none came."""
    if len(cmd_t_s) == 0:
        return [np.arange(len(t_s))]
    wanted = moving(cmd_x, cmd_z)
    last = np.searchsorted(cmd_t_s, t_s, side='right') - 1
    # The driver stands once no command came for its cmd_vel_timeout.
    held = (last >= 0) & (t_s - cmd_t_s[np.maximum(last, 0)] <= hold_s)
    # A stretch begins at a wanted command that follows none.
    begins = np.cumsum(wanted & ~np.concatenate([[False], wanted[:-1]]))
    out = []
    for stretch in np.unique(begins[wanted]):
        mine = held & wanted[np.maximum(last, 0)] & (begins[np.maximum(last, 0)] == stretch)
        if mine.any():
            out.append(np.flatnonzero(mine))
    return out


Approach = namedtuple('Approach', 'bag t r yaw')  # yaw: /odom's (times s, yaw rad)


def front_approaches(bags, prefix='/sonar', moving=forward, hold_s=HOLD_S):
    """An Approach (bag, front times s, front ranges m, the bag's /odom) for each
    approach in each bag (approaches)."""
    for bag in bags:
        ranges, cmd, yaw = read_bag(bag, prefix, odom=True)
        t, r = ranges['front']
        if len(t) == 0:
            raise RuntimeError(f"no messages on {prefix}/front in '{bag}'")
        found = approaches(t, *cmd, moving=moving, hold_s=hold_s)
        if not found:
            raise RuntimeError(f"'{bag}' has cmd_vel but no {moving.__name__} stretch")
        for k in found:
            yield Approach(str(bag), t[k], r[k], yaw)


def measure(bags, prefix='/sonar', **rule):
    """[{bag, readings, reach_m (None: not heard), from_start, marks}], one per approach
    in each bag, front sonar. from_start: the run began with the approach (within gap
    readings of its first), so the edge may be heard further than reach_m, or it is no
    edge but a wall ahead. marks: the run's indices."""
    rows = []
    for a in front_approaches(bags, prefix):
        run = nearest_run(a.r, **rule)
        rows.append({'bag': a.bag, 'readings': len(a.r),
                     'reach_m': None if run is None else float(a.r[run[0]]),
                     'from_start': run is not None and run[0] <= rule.get('gap', GAP),
                     'marks': [] if run is None else [int(k) for k in run]})
    return rows


def box_entry(rows):
    """The box's edge_m {low, high, why} from the approaches; ValueError if none heard
    the corner begin."""
    begun = [row['reach_m'] for row in rows
             if row['reach_m'] is not None and not row['from_start']]
    if not begun:
        raise ValueError(
            f'in none of {len(rows)} approaches was the corner heard begin: ' +
            ('an echo from the first reading on is a wall, or a start too near: start '
             '1.5-2 m from the corner, its faces 45 degrees off the heading'
             if any(row['from_start'] for row in rows) else
             'walk nearer, or check that the corner lies on the front axis'))
    silent = sum(row['reach_m'] is None for row in rows)
    why = f'edge_reach: heard out to {min(begun):.2f}-{max(begun):.2f} m in ' \
          f'{len(begun)} of {len(rows)} approaches at a box corner'
    if silent:  # an edge unheard at one approach may be unheard anywhere short of it
        why += f'; {silent} not heard, so low is 0'
    if len(begun) + silent < len(rows):
        why += f'; {len(rows) - len(begun) - silent} heard from the start, left out'
    return {'low': 0.0 if silent else round(min(begun), 3),
            'high': round(max(begun), 3), 'why': why}


def write_box(path, name, entry):
    """Set the number `name` in the box file at path (made if missing), keep its other numbers, and
    replace the file only once the new one loads as a sonar box."""
    path = Path(path)
    doc = {}
    if path.exists():
        load_sonar_box(path)  # a file that is no box is refused by its own name
        doc = yaml.safe_load(path.read_text())
    doc[name] = entry
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f'.{path.name}.')
    try:
        with os.fdopen(fd, 'w') as f:
            yaml.safe_dump(doc, f, sort_keys=True)
        load_sonar_box(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def report(prog, name, rows, describe, entry_of, args, moving=forward, what='approach'):
    """Print each approach (describe(row) says what was heard), plot them if asked, and
    settle the box's entry for `name`."""
    if args.json:
        print(json.dumps(rows))
    lines = [f'{what} {k}: {row["bag"]}, {row["readings"]} readings: '
             f'{describe(row)}' for k, row in enumerate(rows, 1)]
    if not args.json:
        print('\n'.join(lines))
    if args.plot:
        from fql_sim.bag_plot import plot_approaches

        series = front_approaches(args.bags, args.prefix, moving)
        try:
            plot_approaches(args.plot, [(line, a.t, a.r, row['marks']) for line, row, a
                                        in zip(lines, rows, series, strict=True)],
                            f'measured ({name})')
        except OSError as err:
            sys.exit(f'{prog}: cannot write the plot {args.plot}: {err.strerror or err}')
        print(f'{prog}: plotted the approaches in {args.plot}', file=sys.stderr)
    settle(prog, name, entry_of, rows, args)


def settle(prog, name, entry_of, rows, args):
    """Print the box's entry for `name` that entry_of makes of the rows, and write it
    into args.box; on a failure exit with its reason."""
    try:
        entry = entry_of(rows)
        if args.box:
            write_box(args.box, name, entry)
    except (ValueError, OSError) as err:
        sys.exit(f'{prog}: {err}')
    if not args.json:
        print(f'{name}: {{low: {entry["low"]}, high: {entry["high"]}, why: "{entry["why"]}"}}')
    if args.box:
        print(f'{prog}: wrote {name} into {args.box}', file=sys.stderr)


def add_run_options(p, name):
    """The options that say where the echoes are, what a run of them is (steady_runs),
    and which box file gets the number `name`."""
    p.add_argument('bags', nargs='+', help='rosbag2 folders')
    p.add_argument('--prefix', default='/sonar', help='the Range topics are PREFIX/front ...')
    p.add_argument('--step', type=float, default=0.1, help='m, the most one reading may be '
                   'longer than the next in a run')
    p.add_argument('--noise', type=float, default=0.03, help='m, the most it may be shorter')
    p.add_argument('--gap', type=int, default=GAP, help='readings a run may skip (lost or '
                   'stray)')
    p.add_argument('--steady', type=int, default=5, help='readings a run needs')
    p.add_argument('--box', default='', help=f'a sonar box file to set {name} in')
    p.add_argument('--json', action='store_true', help='print the approaches as JSON')
    p.add_argument('--plot', default='', help='a PNG of what the front sonar heard in each '
                   'approach, the echoes measured marked')


def run_rule(args):
    return {'step_m': args.step, 'noise_m': args.noise, 'gap': args.gap,
            'steady': args.steady}


def main(argv=None):
    p = argparse.ArgumentParser(prog='edge_reach', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    add_run_options(p, 'edge_m')
    args = p.parse_args(argv)
    try:
        rows = measure(args.bags, args.prefix, **run_rule(args))
    except (RuntimeError, ValueError, OSError) as err:
        sys.exit(f'edge_reach: {err}')
    report('edge_reach', 'edge_m', rows, describe, box_entry, args)


def describe(row):
    return 'not heard' if row['reach_m'] is None else \
        f'heard from {row["reach_m"]:.2f} m' + \
        (' (from the start: left out)' if row['from_start'] else '')


if __name__ == '__main__':
    main()
