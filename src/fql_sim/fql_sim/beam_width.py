"""How wide your sonars' beam is (the sonar box's beam_deg), from bags of the robot
walking straight past a thin pole.

Stand a thin hard pole upright (a broom handle or a pipe, 2-5 cm thick) 2-2.5 m ahead of
the robot, its centre --offset m beside the front sonar's axis (0.3 m: measure it from
the line the sonar looks along), with nothing else within 1 m of the pole and nothing
ahead within 4 m. Walk the robot straight on until the pole is beside it, and record
it (bash ros2_ws/run_robot.sh --record, the robot driven forward by hand). The front
sonar hears the pole from as far as a pole that thick echoes (the cylinder_m of the
box) until the pole leaves its beam; at the last echo the pole's centre lies beam_deg
off the axis, and by the next ping it has left it. The pole lay, along the axis,

    ahead = sqrt((reading + pole radius)^2 - offset^2)

at each reading; the beam's edge is put half a ping's walk past the last echo,
so tan(beam_deg) = offset / (ahead at the last echo - half a ping's walk), half a
ping's walk at most wrong either way.

Each stretch of forward commands in a bag is one approach (as edge_reach's); the pole's
run is the steady run of echoes that came nearest among those that ended before the
approach did.

    beam_width runs/pole1 runs/pole2 --offset 0.3 --radius 0.0125
    beam_width runs/pole* --offset 0.3 --radius 0.0125 --box box.yaml
Reading a bag needs the extras (rosbags): bash ros2_ws/setup.sh --extras.
"""

import argparse
import math
import sys

import numpy as np

from fql_sim.edge_reach import (
    GAP,
    add_run_options,
    front_approaches,
    report,
    run_rule,
    settle,
    steady_runs,
)


def pole_run(r_m, gap=GAP, **rule):
    """The indices of the pole's run (the nearest of the steady runs that ended more
    than gap readings before the readings do), or None; ValueError if the only steady
    runs last to the end (the pole was still in the beam, or a wall is ahead)."""
    r_m = np.asarray(r_m, dtype=float)
    runs = steady_runs(r_m, gap=gap, **rule)
    ended = [run for run in runs if run[-1] < len(r_m) - 1 - gap]
    if runs and not ended:
        raise ValueError(f'heard until the approach ended (last at {r_m[runs[0][-1]]:.2f} '
                         'm): walk on until the pole is beside the robot, with nothing '
                         'ahead within 4 m')
    return min(ended, key=lambda run: r_m[run[-1]]) if ended else None


def measure(bags, offset_m, radius_m, prefix='/sonar', **rule):
    """[{bag, readings, first_m, last_m, beam_deg, why, marks, from_start}], one per
    approach in each bag, front sonar; first_m and after it None where the pole was not
    heard, the reason in 'why'; marks the pole's run's indices; from_start: heard from
    the approach's first readings on, so first_m is no reach."""
    rows = []
    for bag, _, r, _ in front_approaches(bags, prefix):
        row = {'bag': bag, 'readings': len(r), 'first_m': None, 'last_m': None,
               'beam_deg': None, 'why': 'not heard', 'marks': [], 'from_start': False}
        try:
            run = pole_run(r, **rule)
        except ValueError as err:
            run, row['why'] = None, str(err)
        if run is not None:
            row.update(first_m=float(r[run[0]]), last_m=float(r[run[-1]]),
                       from_start=bool(run[0] <= rule.get('gap', GAP)),
                       marks=[int(k) for k in run])
            row.update(edge(r, run, offset_m, radius_m))
        rows.append(row)
    return rows


def edge(r_m, run, offset_m, radius_m):
    """{beam_deg, why} from the pole's run: the beam's edge half a ping's walk past the
    last echo, a ping's walk the run's mean (the robot walks at one speed)."""
    last = r_m[run[-1]]
    if last + radius_m <= offset_m:
        return {'why': f'last heard at {last:.2f} m, nearer than the offset {offset_m:g} m: '
                       'is it measured from the front sonar\'s axis?'}
    ahead = np.sqrt(np.maximum((r_m[run] + radius_m) ** 2 - offset_m ** 2, 0.0))
    walk = (ahead[0] - ahead[-1]) / (run[-1] - run[0])
    return {'beam_deg': math.degrees(math.atan2(offset_m, ahead[-1] - max(walk, 0.0) / 2)),
            'why': ''}


def box_entry(rows, offset_m, radius_m):
    """The box's beam_deg {low, high, why} from the approaches; ValueError if in none
    of them the pole left the beam."""
    widths = [row['beam_deg'] for row in rows if row['beam_deg'] is not None]
    if not widths:
        reasons = sorted({row['why'] for row in rows})
        raise ValueError(f'in none of {len(rows)} approaches did the pole leave the beam: '
                         + '; '.join(reasons))
    why = f'beam_width: the pole ({offset_m:g} m beside, {radius_m:g} m radius) left ' \
          f'the beam at {min(widths):.1f}-{max(widths):.1f} degrees in {len(widths)} ' \
          f'of {len(rows)} approaches'
    return {'low': round(min(widths), 1), 'high': round(max(widths), 1), 'why': why}


def cylinder_entry(rows, radius_m):
    """The box's cylinder_m {low, high, why}: where the pole was first heard, in the
    approaches begun out of its reach; ValueError if none was."""
    begun = [row['first_m'] for row in rows if row['first_m'] is not None and
             not row['from_start']]
    if not begun:
        raise ValueError(f'in none of {len(rows)} approaches was the pole first heard after '
                         'the start: start further from it than it echoes (3 m)')
    return {'low': round(min(begun), 2), 'high': round(max(begun), 2),
            'why': f'beam_width: a pole {radius_m:g} m in radius first heard at '
                   f'{min(begun):.2f}-{max(begun):.2f} m in {len(begun)} of {len(rows)} '
                   'approaches'}


def main(argv=None):
    p = argparse.ArgumentParser(prog='beam_width', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    add_run_options(p, 'beam_deg')
    p.add_argument('--offset', type=float, required=True,
                   help='m, from the front sonar\'s axis to the pole\'s centre')
    p.add_argument('--radius', type=float, required=True, help='m, the pole\'s radius')
    p.add_argument('--cylinder', action='store_true', help='also set cylinder_m: where the '
                   'pole was first heard (a pole as thick as your chair legs)')
    args = p.parse_args(argv)
    if not (args.offset > 0 and args.radius >= 0):
        p.error(f'need --offset > 0 and --radius >= 0, got {args.offset:g} and '
                f'{args.radius:g}')
    try:
        rows = measure(args.bags, args.offset, args.radius, args.prefix, **run_rule(args))
    except (RuntimeError, ValueError, OSError) as err:
        sys.exit(f'beam_width: {err}')
    try:  # both numbers or neither
        cylinder = cylinder_entry(rows, args.radius) if args.cylinder else None
    except ValueError as err:
        sys.exit(f'beam_width: {err}')
    report('beam_width', 'beam_deg', rows, describe,
           lambda rows: box_entry(rows, args.offset, args.radius), args)
    if cylinder:
        settle('beam_width', 'cylinder_m', lambda _: cylinder, rows, args)


def describe(row):
    return row['why'] if row['beam_deg'] is None else \
        f'heard from {row["first_m"]:.2f} m to {row["last_m"]:.2f} m: ' \
        f'{row["beam_deg"]:.1f} degrees' + (' (from the start)' if row['from_start'] else '')


if __name__ == '__main__':
    main()
