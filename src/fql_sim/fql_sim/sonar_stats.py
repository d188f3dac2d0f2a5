"""What the sonars heard in a recording, per sensor, beside the sim's hc_sr04 preset.

    sonar_stats run.bag            (a folder from ros2 bag record / run_robot.sh --record)
    sonar_stats run.bag --json

Loss is the share of +inf readings (no echo, REP 117), too close the share of -inf,
invalid the share of NaN.
An outlier is a finite reading more than --outlier m shorter than the readings on
both sides of it: crosstalk, or an echo off something that is not there. Noise is the
standard deviation about each still stretch's median (the robot still: the last
cmd_vel all zero for --settle s; a bag with no cmd_vel is taken as still throughout).
Reading the bag needs the extras (rosbags): bash ros2_ws/setup.sh --extras.
"""

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from fql_sim.sonar import SONAR_PRESETS

SENSORS = ('left', 'front', 'right')
NS = 1e9


def outliers(r_m, outlier_m):
    """Finite readings more than outlier_m shorter than the finite reading before them and
    the one after them (looking one further past a lost echo). A step in the distance is
    shorter than one side only."""
    finite = np.where(np.isfinite(r_m), r_m, np.nan)
    w = np.lib.stride_tricks.sliding_window_view(
        np.concatenate([np.full(2, np.nan), finite, np.full(2, np.nan)]), 5)
    before = np.where(np.isnan(w[:, 1]), w[:, 0], w[:, 1])
    after = np.where(np.isnan(w[:, 3]), w[:, 4], w[:, 3])
    with np.errstate(invalid='ignore'):  # NaN compares False: an edge is no outlier
        return (finite < before - outlier_m) & (finite < after - outlier_m)


def still_at(t_s, cmd_t_s, cmd_moving, settle_s):
    """Whether the robot stood still at each time: its last command was a stop, settle_s
    or more before. With no commands at all, it never moved."""
    if len(cmd_t_s) == 0:
        return np.ones(len(t_s), dtype=bool), np.zeros(len(t_s), dtype=int)
    # A stretch is one run of stop commands, from the first of them.
    starts = np.flatnonzero(~cmd_moving & np.concatenate([[True], cmd_moving[:-1]]))
    if len(starts) == 0:
        return np.zeros(len(t_s), dtype=bool), np.zeros(len(t_s), dtype=int)
    last = np.maximum(np.searchsorted(cmd_t_s, t_s, side='right') - 1, 0)
    stretch = np.searchsorted(starts, last, side='right') - 1
    stopped = (t_s >= cmd_t_s[0]) & ~cmd_moving[last] & (stretch >= 0)
    began = cmd_t_s[starts[np.maximum(stretch, 0)]]
    return stopped & (t_s - began >= settle_s), stretch


def sensor_stats(t_s, r_m, still, stretch, outlier_m=0.1):
    """The figures of one sensor: times (s), ranges (m), still mask, stretch ids."""
    n = len(r_m)
    if n < 2:
        raise ValueError(f'{n} readings: too few for a rate')
    odd = outliers(r_m, outlier_m)
    calm = still & np.isfinite(r_m) & ~odd
    noise = None
    if calm.sum() >= 10:
        dev = [r_m[calm & (stretch == s)] for s in np.unique(stretch[calm])]
        noise = float(np.concatenate([d - np.median(d) for d in dev]).std())
    return {
        'readings': n,
        'rate_hz': float((n - 1) / (t_s[-1] - t_s[0])),
        'lost': float(np.isposinf(r_m).mean()),
        'too_close': float(np.isneginf(r_m).mean()),
        'invalid': float(np.isnan(r_m).mean()),  # NaN: no distance at all (a bad line)
        'outliers': float(odd.mean()),
        'noise_m': noise,
        'still_readings': int(calm.sum()),
    }


def read_bag(path, prefix, odom=False):
    """{sensor: (times s, ranges m)}, and cmd_vel's (times s, linear.x, angular.z); with
    odom, also /odom's (times s, yaw rad)."""
    try:
        from rosbags.rosbag2 import Reader, ReaderError
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise RuntimeError('sonar_stats needs rosbags: bash ros2_ws/setup.sh --extras') from None
    store = get_typestore(Stores.ROS2_JAZZY)
    topics = {f'{prefix}/{s}': s for s in SENSORS}
    ranges = {s: ([], []) for s in SENSORS}
    cmd, yaw = ([], [], []), ([], [])
    try:
        with Reader(Path(path)) as reader:
            for conn, stamp, data in reader.messages():
                if conn.topic in topics:
                    msg = store.deserialize_cdr(data, conn.msgtype)
                    times, values = ranges[topics[conn.topic]]
                    times.append(stamp / NS)
                    values.append(msg.range)
                elif conn.topic == '/cmd_vel':
                    msg = store.deserialize_cdr(data, conn.msgtype)
                    cmd[0].append(stamp / NS)
                    cmd[1].append(msg.linear.x)
                    cmd[2].append(msg.angular.z)
                elif odom and conn.topic == '/odom':
                    q = store.deserialize_cdr(data, conn.msgtype).pose.pose.orientation
                    yaw[0].append(stamp / NS)
                    yaw[1].append(math.atan2(2 * (q.w * q.z + q.x * q.y),
                                             1 - 2 * (q.y * q.y + q.z * q.z)))
    except (ReaderError, OSError) as err:
        raise RuntimeError(f"cannot read '{path}' as a rosbag2 bag: {err}") from None
    out = ({s: (np.array(t), np.array(r, dtype=float)) for s, (t, r) in ranges.items()},
           tuple(np.array(c, dtype=float) for c in cmd))
    return (*out, tuple(np.array(v, dtype=float) for v in yaw)) if odom else out


def report(path, prefix='/sonar', settle_s=1.0, outlier_m=0.1):
    ranges, (cmd_t, cmd_x, cmd_z) = read_bag(path, prefix)
    cmd_moving = (cmd_x != 0) | (cmd_z != 0)
    figures = {}
    for sensor, (t, r) in ranges.items():
        if len(t) == 0:
            raise RuntimeError(f"no messages on {prefix}/{sensor} in '{path}'")
        still, stretch = still_at(t, cmd_t, cmd_moving, settle_s)
        figures[sensor] = sensor_stats(t, r, still, stretch, outlier_m)
    return figures


def main(argv=None):
    p = argparse.ArgumentParser(prog='sonar_stats', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('bag', help='a rosbag2 folder')
    p.add_argument('--prefix', default='/sonar', help='the Range topics are PREFIX/left ...')
    p.add_argument('--settle', type=float, default=1.0,
                   help='s after a stop before the robot counts as still (the gait ends)')
    p.add_argument('--outlier', type=float, default=0.1, help='m below the neighbours')
    p.add_argument('--json', action='store_true')
    args = p.parse_args(argv)
    try:
        figures = report(args.bag, args.prefix, args.settle, args.outlier)
    except (RuntimeError, ValueError) as err:
        sys.exit(f'sonar_stats: {err}')
    if args.json:
        print(json.dumps(figures))
        return
    preset = SONAR_PRESETS['hc_sr04']
    print(f'{"sensor":8s} {"readings":>8s} {"rate Hz":>8s} {"lost":>6s} {"close":>6s} '
          f'{"invalid":>7s} {"outlier":>7s} {"noise mm":>8s}')
    for sensor, f in figures.items():
        noise = '-' if f['noise_m'] is None else f'{f["noise_m"] * 1000:.1f}'
        print(f'{sensor:8s} {f["readings"]:8d} {f["rate_hz"]:8.2f} {f["lost"]:6.3f} '
              f'{f["too_close"]:6.3f} {f["invalid"]:7.3f} {f["outliers"]:7.3f} {noise:>8s}')
    print(f'{"hc_sr04":8s} {"(sim)":>8s} {"":8s} {preset["dropout"]:6.3f} {"":6s} {"":7s} '
          f'{preset["crosstalk"]:7.3f} {preset["noise_m"] * 1000:8.1f}   '
          '(lost: random loss only; specular loss comes on top)')


if __name__ == '__main__':
    main()
