"""How far off a flat wall's normal your sonars still hear it (the sonar box's
plane_deg), from bags of the robot turning in place in front of it.

Stand the robot 0.4-0.6 m from a flat hard wall (or a large panel, 1.5 m wide or
more), with nothing else within 1.5 m, and turn it in place, at one speed, two full
turns or more, recording /sonar/front, /cmd_vel and /odom (bash ros2_ws/run_robot.sh
--record, or the driver with `ros2 bag record`). The front sonar hears the wall once a
turn, while its axis lies within the plane limit of the wall's normal: an arc of twice
the limit. A full turn takes the time from one arc of the wall to the next, the two
told from other walls' arcs by the odometry's heading (which need be right only within
30 degrees a turn), so the odometry's turn rate is not needed:

    limit = 180 degrees x (the arc's time + one ping) / (a turn's time)

Each stretch of turn commands (cmd_vel angular.z not 0, no linear.x) in a bag is one
turn; the wall's arcs are the steady runs of echoes within --within m of the nearest.
The limit rises with range beyond 0.6 m (fql_sim.echoes), and what the box calls
plane_deg is its value out to 0.6 m: a wall heard further is taken back along the
measured rise.

    plane_limit runs/turn1 runs/turn2
    plane_limit runs/turn* --box box.yaml
Reading a bag needs the extras (rosbags): bash ros2_ws/setup.sh --extras.
"""

import argparse
import math
import sys

import numpy as np

from fql_sim.echoes import EchoModel
from fql_sim.edge_reach import (
    add_run_options,
    front_approaches,
    report,
    run_rule,
    steady_runs,
    turning,
)


def arcs(t_s, r_m, within_m=0.1, **rule):
    """[(first s, last s, median range m)] of the nearest wall's arcs, in time order:
    the steady runs whose median reading lies within within_m of the nearest one's."""
    r_m = np.asarray(r_m, dtype=float)
    runs = steady_runs(r_m, **rule)
    if not runs:
        return []
    ranges = [float(np.median(r_m[run])) for run in runs]
    near = min(ranges)
    return sorted((float(t_s[run[0]]), float(t_s[run[-1]]), r)
                  for run, r in zip(runs, ranges, strict=True) if r <= near + within_m)


def turn_time(middles, yaw=None):
    """A full turn's time (s) and how it was found: between arcs of one wall a turn
    apart, their headings on /odom (t s, yaw rad) 360 +- 30 degrees apart, so that the
    arcs of other walls as near count for nothing; from /odom's rate where no arcs are
    a turn apart; with no /odom, between successive arcs (one wall)."""
    middles = np.asarray(middles, dtype=float)
    if yaw is None or len(yaw[0]) < 2:
        return float(np.median(np.diff(middles))), 'no /odom: one wall assumed'
    t, a = yaw
    heading = np.interp(middles, t, np.unwrap(a))
    apart = np.abs(heading[None, :] - heading[:, None])
    i, j = np.nonzero((np.abs(apart - 2 * math.pi) < math.radians(30)) &
                      (middles[None, :] > middles[:, None]))
    if len(i):
        return float(np.median(middles[j] - middles[i])), 'arcs a turn apart on /odom'
    rate = abs(np.polyfit(t, np.unwrap(a), 1)[0])
    if rate == 0:
        raise ValueError('/odom did not turn: is the robot turning in place?')
    return 2 * math.pi / rate, "/odom's turn rate"


def limits(t_s, found, turn_s):
    """The plane limit (degrees) at each arc: a ping the median time between readings."""
    ping = float(np.median(np.diff(t_s)))
    return [180.0 * (b - a + ping) / turn_s for a, b, _ in found]


def whole(t_s, found):
    """The arcs the stretch did not cut: begun after its first ping, ended before its
    last."""
    ping = float(np.median(np.diff(t_s)))
    return [arc for arc in found if arc[0] > t_s[0] + ping and arc[1] < t_s[-1] - ping]


def measure(bags, prefix='/sonar', within_m=0.1, **rule):
    """[{bag, readings, arcs, range_m, turn_s, how, limits_deg, why, marks}], one per
    turn in each bag, front sonar; limits_deg empty where the turn gave none, the reason
    in 'why'; marks the indices of the whole arcs' echoes."""
    rows = []
    for bag, t, r, (t_yaw, yaw) in front_approaches(bags, prefix, moving=turning):
        mine = (t_yaw >= t[0]) & (t_yaw <= t[-1])
        found = arcs(t, r, within_m, **rule)
        kept = whole(t, found) if len(r) > 1 else []
        inside = np.zeros(len(t), dtype=bool)
        for a, b, at in kept:
            inside |= (t >= a) & (t <= b) & (np.abs(r - at) <= within_m)
        row = {'bag': bag, 'readings': len(r), 'arcs': len(found), 'range_m': None,
               'turn_s': None, 'how': '', 'limits_deg': [], 'why': '',
               'marks': np.flatnonzero(inside).tolist()}
        if len(kept) < 2:
            row['why'] = f'{len(kept)} whole arcs of the wall ({len(found)} in all): turn ' \
                         'two full turns or more, in front of one wall, nothing else ' \
                         'within 1.5 m'
        else:
            row['turn_s'], row['how'] = turn_time([(a + b) / 2 for a, b, _ in kept],
                                                  (t_yaw[mine], yaw[mine]))
            row['limits_deg'] = limits(t, kept, row['turn_s'])
            row['range_m'] = float(np.median([arc[2] for arc in kept]))
        rows.append(row)
    return rows


def box_entry(rows):
    """The box's plane_deg {low, high, why}: the lowest and highest of the turns'
    median arcs, each taken back to the plane_deg of the nominal curve at the turn's
    range (plane_deg moves the whole curve: echoes.shifted); a turn's median, as an arc
    begun while the gait was starting is long. ValueError if no turn gave one."""
    model = EchoModel()
    turns = [row for row in rows if row['limits_deg']]
    if not turns:
        raise ValueError(f'none of {len(rows)} turns gave a whole arc of the wall: ' +
                         '; '.join(sorted({row['why'] for row in rows})))
    near = [float(np.median(row['limits_deg']) - model.plane_limit_deg(row['range_m']))
            + model.plane_deg for row in turns]
    ranges = [row['range_m'] for row in turns]
    why = f'plane_limit: a wall at {min(ranges):.2f}-{max(ranges):.2f} m, {len(turns)} of ' \
          f'{len(rows)} turns ({sum(len(row["limits_deg"]) for row in turns)} arcs), ' \
          f'{min(near):.1f}-{max(near):.1f} degrees'
    return {'low': round(min(near), 1), 'high': round(max(near), 1), 'why': why}


def main(argv=None):
    p = argparse.ArgumentParser(prog='plane_limit', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    add_run_options(p, 'plane_deg')
    p.add_argument('--within', type=float, default=0.1,
                   help='m: the wall\'s arcs are the runs this near the nearest one')
    args = p.parse_args(argv)
    try:
        rows = measure(args.bags, args.prefix, args.within, **run_rule(args))
    except (RuntimeError, ValueError, OSError) as err:
        sys.exit(f'plane_limit: {err}')
    report('plane_limit', 'plane_deg', rows, describe, box_entry, args, moving=turning,
           what='turn')


def describe(row):
    degrees = ', '.join(f'{v:.1f}' for v in row['limits_deg'])
    return row['why'] or f'{row["arcs"]} arcs at {row["range_m"]:.2f} m, a turn in ' \
        f'{row["turn_s"]:.1f} s ({row["how"]}): {degrees} degrees'

if __name__ == '__main__':
    main()
